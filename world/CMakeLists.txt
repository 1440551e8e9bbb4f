# mrtmp::world: the world's knowledge base (no DDS); mrtmp-world: its process.
mrtmp_library(world SOURCES src/world_state.cpp DEPS mrtmp::common)
mrtmp_executable(mrtmp-world SOURCES src/main.cpp src/world_node.cpp DEPS mrtmp::world mrtmp::idl)

if(MRTMP_BUILD_TESTS)
  mrtmp_test(world_test SOURCES test/world_state_test.cpp DEPS mrtmp::world)
endif()
