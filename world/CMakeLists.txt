# mrtmp::world: the world's knowledge base (no DDS); mrtmp-world: its process.
add_library(mrtmp_world src/world_state.cpp)
add_library(mrtmp::world ALIAS mrtmp_world)
target_include_directories(mrtmp_world PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(mrtmp_world PUBLIC mrtmp::common)
mrtmp_warnings(mrtmp_world)

add_executable(mrtmp-world src/main.cpp src/world_node.cpp)
target_link_libraries(mrtmp-world PRIVATE mrtmp::world mrtmp::idl)
mrtmp_warnings(mrtmp-world)
install(TARGETS mrtmp-world RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

if(MRTMP_BUILD_TESTS)
  add_executable(world_test test/world_state_test.cpp)
  target_link_libraries(world_test PRIVATE mrtmp::world GTest::gtest_main)
  mrtmp_warnings(world_test)
  gtest_discover_tests(world_test DISCOVERY_TIMEOUT 60)
endif()
