find_package(GTest REQUIRED)
include(GoogleTest)

set(BEAMSENSE_INTEGRATION_TESTS cli_test service_test fe_truth_test live_view_browser_test report_test)

# One test file per module, in the folder of its layer: tests/<layer>/<module>_test.cpp becomes
# the executable <module>_test. The shared helpers (alloc_counter.hpp, loopback.hpp, ...) and
# the test data stay at the top of tests/.
# tests/capi/ has its own CMakeLists.txt (C programs, export and install checks).
file(GLOB BEAMSENSE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/*_test.cpp)
list(FILTER BEAMSENSE_TEST_SOURCES EXCLUDE REGEX "/tests/capi/")
foreach(src ${BEAMSENSE_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE beamsense fmt::fmt GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    BEAMSENSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    BEAMSENSE_CLI="$<TARGET_FILE:beamsense_cli>")
  add_dependencies(${name} beamsense_cli)
  if(name STREQUAL hdf5_io_test)
    # makes its input files with the C library
    target_include_directories(${name} PRIVATE ${BEAMSENSE_HDF5_INCLUDE})
    target_link_libraries(${name} PRIVATE ${BEAMSENSE_HDF5_LINK_NAME})
  endif()
  # Labels: `unit` tests exercise the library in-process (also run under the sanitizers);
  # `integration` tests run programs (the CLI, serve/replay, ccx, Chromium).
  if(name IN_LIST BEAMSENSE_INTEGRATION_TESTS)
    set(label integration)
  else()
    set(label unit)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS ${label})
endforeach()

# The layering check of cmake/CheckLayers.cmake, as a test: on the tree as it is, and on a
# copy with a lower layer including a higher one, which it must refuse (WILL_FAIL).
add_test(NAME layering COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${PROJECT_SOURCE_DIR}/cmake/CheckLayers.cmake)
set(_bad ${CMAKE_CURRENT_BINARY_DIR}/layering-violation)
add_test(NAME layering_refuses_a_wrong_include
         COMMAND ${CMAKE_COMMAND} -DROOT=${_bad} -P ${PROJECT_SOURCE_DIR}/cmake/CheckLayers.cmake)
set_tests_properties(layering_refuses_a_wrong_include PROPERTIES WILL_FAIL TRUE FIXTURES_REQUIRED layering_bad_tree)
add_test(NAME layering_bad_tree_setup
         COMMAND ${CMAKE_COMMAND} -DOUT=${_bad} -P ${CMAKE_CURRENT_SOURCE_DIR}/make_layering_violation.cmake)
set_tests_properties(layering_bad_tree_setup PROPERTIES FIXTURES_SETUP layering_bad_tree)
set_tests_properties(layering layering_refuses_a_wrong_include layering_bad_tree_setup PROPERTIES LABELS unit)

# The C API's tests (C99 programs, the allocation check, the exports, Python ctypes).
add_subdirectory(capi)

# The rotor's documentation tables (docs/rotor.md): `build/bin/rotor_tables` prints them.
add_executable(rotor_tables rotor/rotor_tables.cpp)
target_link_libraries(rotor_tables PRIVATE beamsense fmt::fmt)
target_include_directories(rotor_tables PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
set_target_properties(rotor_tables PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
