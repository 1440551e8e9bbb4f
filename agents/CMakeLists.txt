# agents/: one robot's agent.
#   mrtmp::agents  an agent's knowledge of the world and its obstacle selection (no DDS)
#   mrtmp::motion  the motion layer: kinematics-based IK, side grasps, FCL and SIMD sphere
#                  collision checking, OMPL planning, time parameterisation (no DDS)
#   mrtmp::task    task planning: AND/OR graphs, their domain files, the network (no
#                  geometry, no DDS)
#   mrtmp-agent    the agent process
# The sphere checker's kernel is one source compiled once per instruction set; the
# checker picks the widest the CPU runs (sphere_checker.h).
set(MRTMP_SPHERE_KERNELS src/motion/sphere_kernel_portable.cpp)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  list(APPEND MRTMP_SPHERE_KERNELS src/motion/sphere_kernel_avx2.cpp src/motion/sphere_kernel_avx512.cpp)
  set_source_files_properties(src/motion/sphere_kernel_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
  set_source_files_properties(src/motion/sphere_kernel_avx512.cpp PROPERTIES
    # GCC 12's own AVX-512 sqrt intrinsic trips its maybe-uninitialized warning.
    COMPILE_OPTIONS "-mavx512f;-mavx512dq;-mfma;-Wno-maybe-uninitialized")
  set_source_files_properties(src/motion/sphere_kernel_portable.cpp PROPERTIES
    COMPILE_DEFINITIONS MRTMP_HAVE_X86_KERNELS COMPILE_OPTIONS "-Wno-psabi")
endif()
# Their flags differ: never batched into one unity source.
set_source_files_properties(${MRTMP_SPHERE_KERNELS} PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
mrtmp_library(motion
  SOURCES src/motion/collision_checker.cpp src/motion/fcl_checker.cpp src/motion/grasp.cpp
          src/motion/ik.cpp src/motion/seven_joint_ik.cpp src/motion/planner.cpp src/motion/primitives.cpp src/motion/trajectory.cpp
          src/motion/sphere_model.cpp src/motion/sphere_checker.cpp ${MRTMP_SPHERE_KERNELS}
  DEPS mrtmp::common fcl mrtmp_ompl)
mrtmp_library(task SOURCES src/task/and_or_graph.cpp DEPS mrtmp::common)
# Obstacle selection (paper sec. 3.1) uses the motion layer's IK and collision checks; the
# TMP loop joins task and motion planning.
mrtmp_library(agents
  SOURCES src/world_view.cpp src/obstacle_selection.cpp src/motion_layer.cpp src/motion_layer_pick.cpp src/motion_layer_place.cpp src/tmp_loop.cpp
          src/task_book.cpp src/feasibility_oracle.cpp src/motion_claims.cpp src/motion_execution.cpp src/agent_coordinator.cpp src/agent_worker.cpp src/bidder.cpp
  DEPS mrtmp::common mrtmp::motion mrtmp::task)
mrtmp_executable(mrtmp-agent SOURCES src/main.cpp src/agent_node.cpp src/agent_execution.cpp src/fault_injection.cpp DEPS mrtmp::agents mrtmp::wire)

if(MRTMP_BUILD_TESTS)
  mrtmp_test(agents_test SOURCES test/world_view_test.cpp test/obstacle_selection_test.cpp
    test/task_book_test.cpp test/feasibility_oracle_test.cpp test/clearing_walk_test.cpp
    test/motion_claims_test.cpp test/motion_execution_test.cpp test/agent_coordinator_test.cpp
    test/worker_watchdog_test.cpp test/bidder_test.cpp
    DEPS mrtmp::agents)
  mrtmp_test(task_test SOURCES test/task/and_or_graph_test.cpp DEPS mrtmp::task)
  mrtmp_test(motion_test SOURCES test/motion/fcl_checker_test.cpp test/motion/ik_grasp_test.cpp test/motion/seven_joint_ik_test.cpp
    test/motion/planner_test.cpp test/motion/primitives_test.cpp test/motion/sphere_checker_test.cpp
    test/motion/collision_checker_suite_test.cpp
    DEPS mrtmp::motion)
endif()
