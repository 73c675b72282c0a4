# The layers of libbeamsense, lowest first, and which layers each may use (directly).
# One place for both: the CMake targets link exactly these (CMakeLists.txt) and
# cmake/CheckLayers.cmake fails the configuration when a file of a layer includes a header
# of a layer it may not use (docs/architecture.md, "Layers").
set(BEAMSENSE_LAYERS core faults section rotor frontend io hdf5 simulate fe fe_truth stream service study)
set(BEAMSENSE_LAYER_core_DEPS "")
set(BEAMSENSE_LAYER_faults_DEPS core)
set(BEAMSENSE_LAYER_section_DEPS core)
set(BEAMSENSE_LAYER_rotor_DEPS core)
set(BEAMSENSE_LAYER_frontend_DEPS core)
set(BEAMSENSE_LAYER_io_DEPS core faults section frontend)
set(BEAMSENSE_LAYER_hdf5_DEPS core)
set(BEAMSENSE_LAYER_simulate_DEPS core io)
set(BEAMSENSE_LAYER_fe_DEPS core io)
set(BEAMSENSE_LAYER_fe_truth_DEPS core io simulate fe)
set(BEAMSENSE_LAYER_stream_DEPS core io)
set(BEAMSENSE_LAYER_service_DEPS core faults rotor frontend io stream)
set(BEAMSENSE_LAYER_study_DEPS core faults io simulate)
