# mrtmp::allocator: the run's course and the allocation (paper sec. 3.2), no DDS;
# mrtmp-allocator: its process.
mrtmp_library(allocator SOURCES src/run_coordinator.cpp src/cell_runs.cpp src/allocation.cpp DEPS mrtmp::common)
mrtmp_executable(mrtmp-allocator SOURCES src/main.cpp src/allocator_node.cpp
  DEPS mrtmp::allocator mrtmp::wire)

if(MRTMP_BUILD_TESTS)
  mrtmp_test(allocator_test SOURCES test/run_coordinator_test.cpp test/cell_runs_test.cpp test/allocation_test.cpp DEPS mrtmp::allocator)
endif()
