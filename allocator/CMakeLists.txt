# mrtmp::allocator: the run's course and (later) the allocation, no DDS;
# mrtmp-allocator: its process.
add_library(mrtmp_allocator src/run_coordinator.cpp)
add_library(mrtmp::allocator ALIAS mrtmp_allocator)
target_include_directories(mrtmp_allocator PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(mrtmp_allocator PUBLIC mrtmp::common)
mrtmp_warnings(mrtmp_allocator)

add_executable(mrtmp-allocator src/main.cpp src/allocator_node.cpp)
target_link_libraries(mrtmp-allocator PRIVATE mrtmp::allocator mrtmp::idl)
mrtmp_warnings(mrtmp-allocator)
install(TARGETS mrtmp-allocator RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

if(MRTMP_BUILD_TESTS)
  add_executable(allocator_test test/run_coordinator_test.cpp)
  target_link_libraries(allocator_test PRIVATE mrtmp::allocator GTest::gtest_main)
  mrtmp_warnings(allocator_test)
  gtest_discover_tests(allocator_test DISCOVERY_TIMEOUT 60)
endif()
