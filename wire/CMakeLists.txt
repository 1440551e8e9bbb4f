# wire/: mrtmp::wire, the one place where model types become messages and back. Uses
# common and the generated messages (idl/); the roles' DDS adapters call it, and common
# stays free of the generated code.
mrtmp_library(wire SOURCES src/allocation.cpp src/execution.cpp src/motion_claims.cpp src/run_status.cpp src/scene_info.cpp src/world_state.cpp DEPS mrtmp::common mrtmp::idl)

if(MRTMP_BUILD_TESTS)
  mrtmp_test(wire_test SOURCES test/wire_test.cpp DEPS mrtmp::wire)
endif()
