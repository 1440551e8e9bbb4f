# mrtmp::world: the world's knowledge base and its Simbody simulation (no DDS);
# mrtmp-world: its process.
find_package(Simbody REQUIRED)

# Simbody 3.7's headers do not compile as C++20: its one translation unit is C++17, and
# physics.h keeps every Simbody type out of the rest.
add_library(mrtmp_world_physics STATIC src/physics.cpp)
set_target_properties(mrtmp_world_physics PROPERTIES CXX_STANDARD 17 POSITION_INDEPENDENT_CODE ON)
target_include_directories(mrtmp_world_physics SYSTEM PRIVATE ${Simbody_INCLUDE_DIR})
target_link_libraries(mrtmp_world_physics PUBLIC mrtmp::common PRIVATE SimTKsimbody SimTKmath SimTKcommon)
mrtmp_warnings(mrtmp_world_physics)

mrtmp_library(world SOURCES src/world_state.cpp src/command_check.cpp src/simulation.cpp src/cell_simulation.cpp src/cell_commands.cpp src/cell_gripper.cpp src/cell_sleeping.cpp src/cell_contacts.cpp src/shards.cpp src/contact_monitor.cpp
              src/target_ownership.cpp
              DEPS mrtmp::common)
target_link_libraries(mrtmp_world PRIVATE mrtmp_world_physics fcl)
mrtmp_executable(mrtmp-world SOURCES src/main.cpp src/world_node.cpp DEPS mrtmp::world mrtmp::wire)

if(MRTMP_BUILD_TESTS)
  mrtmp_test(world_test SOURCES test/world_state_test.cpp test/command_check_test.cpp test/simulation_test.cpp test/physics_test.cpp
             test/target_ownership_test.cpp
             DEPS mrtmp::world mrtmp_world_physics TIMEOUT 300)
endif()
