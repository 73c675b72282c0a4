cmake_minimum_required(VERSION 3.25)
project(beamsense VERSION 0.1.0 LANGUAGES CXX C  # C: the C API's tests and example
        DESCRIPTION "Real-time modal shape reconstruction of beams from strain sensors")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BEAMSENSE_BUILD_TESTS "Build the unit and integration tests" ON)
option(BEAMSENSE_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(BEAMSENSE_RUNTIME_NO_MALLOC
       "Abort on any Eigen heap allocation inside the per-frame solve (test builds)" OFF)
option(BEAMSENSE_SANITIZE "Build everything with -fsanitize=address,undefined" OFF)
option(BEAMSENSE_FUZZ "Build the libFuzzer harnesses of fuzz/ (clang only; docs/fuzzing.md)" OFF)

if(BEAMSENSE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()
if(BEAMSENSE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "BEAMSENSE_FUZZ=ON needs clang (-DCMAKE_CXX_COMPILER=clang++): libFuzzer is clang's")
  endif()
  # Every library layer gets the coverage instrumentation and the sanitizers; the harnesses
  # (fuzz/CMakeLists.txt) link libFuzzer's main with -fsanitize=fuzzer.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
  # libFuzzer's convention: smaller resource limits (io/limits.hpp), so that an input at a
  # limit stays within the harness's 10 s timeout under the sanitizers.
  add_compile_definitions(FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
# libyaml (Debian libyaml-dev) parses the YAML texts (src/io/yaml_value.cpp); linked by name,
# so the exported targets need no find module.
find_library(BEAMSENSE_LIBYAML yaml)
find_path(BEAMSENSE_LIBYAML_INCLUDE yaml.h)
if(NOT BEAMSENSE_LIBYAML OR NOT BEAMSENSE_LIBYAML_INCLUDE)
  message(FATAL_ERROR "libyaml not found (libyaml.so and yaml.h): install Debian's libyaml-dev")
endif()
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
# HDF5 (Debian libhdf5-dev, the serial C library): the hdf5 layer's strain and shape files.
# Found and linked by name, like libyaml: CMake's FindHDF5 needs the C language enabled, which a
# C++-only consumer of the installed package would then have to enable for find_dependency.
find_path(BEAMSENSE_HDF5_INCLUDE hdf5.h PATH_SUFFIXES hdf5/serial)
find_library(BEAMSENSE_LIBHDF5 NAMES hdf5_serial hdf5)
if(NOT BEAMSENSE_HDF5_INCLUDE OR NOT BEAMSENSE_LIBHDF5)
  message(FATAL_ERROR "libhdf5 not found (hdf5.h and libhdf5_serial.so): install Debian's libhdf5-dev")
endif()
get_filename_component(BEAMSENSE_HDF5_LINK_NAME ${BEAMSENSE_LIBHDF5} NAME_WE)
string(REGEX REPLACE "^lib" "" BEAMSENSE_HDF5_LINK_NAME ${BEAMSENSE_HDF5_LINK_NAME})

# ---- library: one target per layer ---------------------------------------
# src/<layer>/ and include/beamsense/<layer>/; the layers and what each may use are listed
# once, in cmake/Layers.cmake. Each layer links only those (so a symbol of a higher layer
# does not link), and cmake/CheckLayers.cmake fails the configuration when a file includes
# a header of a layer it may not use. `beamsense::beamsense` is every layer (consumers).
include(cmake/Layers.cmake)
include(cmake/CheckLayers.cmake)
set(BEAMSENSE_PRIVATE_DEPS_core fmt::fmt)
set(BEAMSENSE_PRIVATE_DEPS_faults fmt::fmt)
set(BEAMSENSE_PRIVATE_DEPS_section fmt::fmt)
set(BEAMSENSE_PRIVATE_DEPS_rotor fmt::fmt)
set(BEAMSENSE_PRIVATE_DEPS_frontend fmt::fmt)
set(BEAMSENSE_PRIVATE_DEPS_io fmt::fmt yaml)
set(BEAMSENSE_PRIVATE_DEPS_hdf5 fmt::fmt ${BEAMSENSE_HDF5_LINK_NAME})
set(BEAMSENSE_PRIVATE_DEPS_simulate fmt::fmt)
set(BEAMSENSE_PRIVATE_DEPS_fe fmt::fmt)
set(BEAMSENSE_PRIVATE_DEPS_fe_truth fmt::fmt)
set(BEAMSENSE_PRIVATE_DEPS_stream fmt::fmt)
set(BEAMSENSE_PRIVATE_DEPS_service fmt::fmt)
set(BEAMSENSE_PRIVATE_DEPS_study fmt::fmt)
set(BEAMSENSE_LAYER_TARGETS "")
foreach(layer IN LISTS BEAMSENSE_LAYERS)
  file(GLOB _sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/${layer}/*.cpp)
  add_library(beamsense_${layer} STATIC ${_sources})
  add_library(beamsense::${layer} ALIAS beamsense_${layer})
  set_target_properties(beamsense_${layer} PROPERTIES POSITION_INDEPENDENT_CODE ON
                        EXPORT_NAME ${layer})
  target_include_directories(beamsense_${layer} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:include>)
  set(_deps "")
  foreach(dep IN LISTS BEAMSENSE_LAYER_${layer}_DEPS)
    list(APPEND _deps beamsense_${dep})
  endforeach()
  target_link_libraries(beamsense_${layer} PUBLIC Eigen3::Eigen ${_deps}
                        PRIVATE ${BEAMSENSE_PRIVATE_DEPS_${layer}})
  target_compile_options(beamsense_${layer} PRIVATE -Wall -Wextra -Wpedantic)
  if(BEAMSENSE_RUNTIME_NO_MALLOC)
    # PUBLIC so that every translation unit sees the same Eigen (no ODR split).
    target_compile_definitions(beamsense_${layer} PUBLIC EIGEN_RUNTIME_NO_MALLOC BEAMSENSE_RUNTIME_NO_MALLOC)
    # Eigen checks the flag with eigen_assert, which NDEBUG (Release) turns off: keep asserts on.
    target_compile_options(beamsense_${layer} PUBLIC -UNDEBUG)
  endif()
  list(APPEND BEAMSENSE_LAYER_TARGETS beamsense_${layer})
endforeach()
target_include_directories(beamsense_hdf5 PRIVATE ${BEAMSENSE_HDF5_INCLUDE})
# The live view's page (web/), embedded into the service layer at build time.
include(cmake/LiveViewAssets.cmake)

add_library(beamsense INTERFACE)
add_library(beamsense::beamsense ALIAS beamsense)
target_link_libraries(beamsense INTERFACE ${BEAMSENSE_LAYER_TARGETS})

# C API (include/beamsense/beamsense.h): libbeamsense_c, shared and static (docs/c-api.md).
add_subdirectory(src/capi)

# ---- command-line tool ---------------------------------------------------
file(GLOB BEAMSENSE_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/apps/beamsense/*.cpp)
add_executable(beamsense_cli ${BEAMSENSE_APP_SOURCES})
set_target_properties(beamsense_cli PROPERTIES OUTPUT_NAME beamsense
                      RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_link_libraries(beamsense_cli PRIVATE beamsense fmt::fmt CLI11::CLI11)
target_compile_options(beamsense_cli PRIVATE -Wall -Wextra)
# Figures of `study`/`report` (scripts/plot_study.py) and `section` (scripts/plot_section.py):
# looked up in share/beamsense, then here.
target_compile_definitions(beamsense_cli PRIVATE BEAMSENSE_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

# ---- fuzzing (libFuzzer harnesses, docs/fuzzing.md) -----------------------
if(BEAMSENSE_FUZZ)
  enable_testing()
  add_subdirectory(fuzz)
endif()

# ---- tests and benchmarks ------------------------------------------------
if(BEAMSENSE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(BEAMSENSE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
# Python bindings: BEAMSENSE_BUILD_PYTHON is ON when pybind11 and numpy are found (python/).
add_subdirectory(python)

# ---- install and package config ------------------------------------------
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS beamsense ${BEAMSENSE_LAYER_TARGETS} EXPORT beamsenseTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS beamsense_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES scripts/plot_study.py scripts/plot_section.py DESTINATION ${CMAKE_INSTALL_DATADIR}/beamsense)
install(FILES examples/circular-beam.yaml examples/circular-beam-5-sensors.yaml
        DESTINATION ${CMAKE_INSTALL_DATADIR}/beamsense/examples)
install(DIRECTORY include/beamsense DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT beamsenseTargets NAMESPACE beamsense::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/beamsense)
configure_package_config_file(cmake/beamsenseConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/beamsenseConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/beamsense)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/beamsenseConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/beamsenseConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/beamsenseConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/beamsense)
