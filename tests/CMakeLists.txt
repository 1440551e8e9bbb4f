# Multi-process, system and fault-injection tests, and benchmarks (bench/).
# Every test here runs inside a private network namespace with only lo up
# (deploy/run-isolated.sh) and on a DDS domain of its own, so tests may run in parallel
# and nothing can leave the machine.
mrtmp_test(system_test ISOLATED TIMEOUT 360
  SOURCES system/bad_input_test.cpp system/deployment_test.cpp system/hand_started_test.cpp system/launcher_test.cpp
          system/network_test.cpp system/pick_test.cpp system/security_test.cpp system/viewer_test.cpp
          system/world_test.cpp system/test_support.cpp
  DEPS mrtmp::deploy mrtmp::idl nlohmann_json::nlohmann_json)
target_compile_definitions(system_test PRIVATE
  MRTMP_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
  MRTMP_BUILD_DIR="${CMAKE_BINARY_DIR}"
  MRTMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(system_test mrtmp mrtmp-world mrtmp-allocator mrtmp-agent)
if(MRTMP_BUILD_VIEWER)
  target_compile_definitions(system_test PRIVATE MRTMP_HAVE_VIEWER=1)
endif()

# Benchmarks: executables that print tables and write JSON; never timed assertions.
mrtmp_tool(mrtmp-bench-mbm SOURCES bench/mbm_bench.cpp
                 DEPS mrtmp::motion nlohmann_json::nlohmann_json)
target_compile_definitions(mrtmp-bench-mbm PRIVATE MRTMP_VERSION="${PROJECT_VERSION}")
# VAMP (KavrakiLab/vamp) beside our planner in mrtmp-bench-mbm --checker all, when given a
# checkout of it and of its two header-only dependencies (not part of the default build).
# It is compiled for this CPU, where Eigen's layouts differ: a shared library of its own
# with hidden symbols (tests/bench/vamp_bridge.h).
set(MRTMP_VAMP_DIR "" CACHE PATH "a KavrakiLab/vamp checkout, for mrtmp-bench-mbm")
set(MRTMP_NIGH_DIR "" CACHE PATH "a KavrakiLab/nigh checkout (VAMP's nearest neighbours)")
set(MRTMP_PDQSORT_DIR "" CACHE PATH "an orlp/pdqsort checkout (VAMP's sort)")
if(MRTMP_VAMP_DIR)
  add_library(mrtmp_vamp_bridge SHARED bench/vamp_bridge.cpp)
  target_include_directories(mrtmp_vamp_bridge SYSTEM PRIVATE ${MRTMP_VAMP_DIR}/src/impl
                             ${MRTMP_NIGH_DIR}/src ${MRTMP_PDQSORT_DIR})
  target_link_libraries(mrtmp_vamp_bridge PRIVATE Eigen3::Eigen)
  target_compile_options(mrtmp_vamp_bridge PRIVATE -march=native -fvisibility=hidden
                         -fvisibility-inlines-hidden)
  set_target_properties(mrtmp_vamp_bridge PROPERTIES CXX_STANDARD 17)
  target_link_libraries(mrtmp-bench-mbm PRIVATE mrtmp_vamp_bridge)
  target_compile_definitions(mrtmp-bench-mbm PRIVATE MRTMP_HAVE_VAMP)
endif()
mrtmp_tool(mrtmp-bench-motion SOURCES bench/motion_bench.cpp DEPS mrtmp::motion nlohmann_json::nlohmann_json)
mrtmp_tool(mrtmp-bench-allocation SOURCES bench/allocation_bench.cpp DEPS mrtmp::allocator nlohmann_json::nlohmann_json)
mrtmp_tool(mrtmp-bench-round SOURCES bench/round_bench.cpp DEPS mrtmp::common nlohmann_json::nlohmann_json)
mrtmp_tool(mrtmp-bench-world SOURCES bench/world_bench.cpp DEPS mrtmp::world mrtmp::motion nlohmann_json::nlohmann_json)

# The world benchmark runs (a short smoke run; the full table runs by hand).
add_test(NAME world_bench_runs
  COMMAND mrtmp-bench-world --objects 6 --seconds 2 --json ${CMAKE_CURRENT_BINARY_DIR}/world_bench.json)
set_tests_properties(world_bench_runs PROPERTIES TIMEOUT 120 LABELS "quick;bench")

# The planner on bundled MotionBenchMaker problems, checking with FCL and then with the
# sphere checker: every solved path must pass the independent FCL check (a smoke test of
# the benchmark; the full set runs by hand).
add_test(NAME mbm_sample_paths_are_valid
  COMMAND mrtmp-bench-mbm --dataset ${CMAKE_CURRENT_SOURCE_DIR}/bench/data/mbm_sample --require-valid
          --checker all --json ${CMAKE_CURRENT_BINARY_DIR}/mbm_sample.json)
set_tests_properties(mbm_sample_paths_are_valid PROPERTIES LABELS "quick;bench")
# The collision-check benchmark runs, and the sphere checker agrees with FCL on 20 000
# random states per scene (a smoke run; the table in docs/motion.md is by hand).
add_test(NAME motion_bench_runs
  COMMAND mrtmp-bench-motion --batches 3 --batch-size 500 --ik-targets 20 --agreement 20000
          --require-agreement --json ${CMAKE_CURRENT_BINARY_DIR}/motion_bench.json)
set_tests_properties(motion_bench_runs PROPERTIES TIMEOUT 120 LABELS "quick;bench")
set_tests_properties(mbm_sample_paths_are_valid PROPERTIES TIMEOUT 120)

# The agents' TMP loop against the world's simulation, in one process (no DDS).
mrtmp_test(tmp_sim_test TIMEOUT 300 SOURCES system/tmp_sim_test.cpp DEPS mrtmp::agents mrtmp::world)
target_compile_definitions(tmp_sim_test PRIVATE MRTMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
mrtmp_tool(mrtmp-bench-andor SOURCES bench/andor_bench.cpp DEPS mrtmp::task nlohmann_json::nlohmann_json)
mrtmp_tool(mrtmp-bench-paper SOURCES bench/paper_bench.cpp DEPS mrtmp::common nlohmann_json::nlohmann_json)
add_dependencies(mrtmp-bench-paper mrtmp mrtmp-world mrtmp-allocator mrtmp-agent)
mrtmp_tool(mrtmp-bench-scale SOURCES bench/scale_bench.cpp DEPS mrtmp::common nlohmann_json::nlohmann_json)
add_dependencies(mrtmp-bench-scale mrtmp mrtmp-world mrtmp-allocator mrtmp-agent)
# Picks in clutter laid out by the bench's own generator, against the feasibility oracle.
mrtmp_tool(mrtmp-bench-clutter SOURCES bench/clutter_bench.cpp
                 DEPS mrtmp::agents nlohmann_json::nlohmann_json)
add_dependencies(mrtmp-bench-clutter mrtmp mrtmp-world mrtmp-allocator mrtmp-agent)
# A fixed subset of it (32 and 64 objects, layout seed 4: one scene where clearing goes
# deep, one where a target stands 2.7 cm from its blocker), asserting that every
# oracle-feasible target is picked with zero collisions; the full table runs by hand.
add_test(NAME clutter_bench_subset
  COMMAND ${PROJECT_SOURCE_DIR}/deploy/run-isolated.sh $<TARGET_FILE:mrtmp-bench-clutter>
          --densities 32,64 --seeds 4 --require-all --timeout 400 --out ${CMAKE_CURRENT_BINARY_DIR}/clutter_bench
          --json ${CMAKE_CURRENT_BINARY_DIR}/clutter_bench.json)
set_tests_properties(clutter_bench_subset PROPERTIES TIMEOUT 900 COST 100 LABELS "slow;bench")

# The AND/OR search benchmark runs (a short smoke run; the table in docs/task_planning.md
# is by hand).
add_test(NAME andor_bench_runs COMMAND mrtmp-bench-andor --repetitions 20)
set_tests_properties(andor_bench_runs PROPERTIES LABELS "quick;bench")

# The fault suite (tests/fault): whole runs through the launcher with a fault injected
# into one role; prints the table. Every scenario runs in CI, inside a private network
# namespace; the network scenarios create namespace hosts of their own (needs root).
mrtmp_tool(mrtmp-fault SOURCES fault/fault_suite.cpp
                 DEPS mrtmp::deploy mrtmp::common nlohmann_json::nlohmann_json)
target_compile_definitions(mrtmp-fault PRIVATE MRTMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(mrtmp-fault mrtmp mrtmp-world mrtmp-allocator mrtmp-agent)
# One ctest entry per scenario (fault_<scenario>), each with its own run directory and
# table. They take turns (RESOURCE_LOCK): their detection deadlines are measured with
# one fault run at a time beside the other tests, which fill the second core.
# COST: the long tests start first (a fresh build has no timings of its own), so that
# with two jobs the rest fill in beside them instead of waiting for them at the end.
foreach(scenario agent-kill agent-kill-restart agent-hang agent-stall worker-stall allocator-kill
                 world-kill partition-short partition-long partition-oneway slow-link lossy-link)
  add_test(NAME fault_${scenario}
    COMMAND ${PROJECT_SOURCE_DIR}/deploy/run-isolated.sh $<TARGET_FILE:mrtmp-fault>
            --scenarios ${scenario} --json ${CMAKE_CURRENT_BINARY_DIR}/fault_${scenario}.json)
  set_tests_properties(fault_${scenario} PROPERTIES TIMEOUT 300 COST 60 RESOURCE_LOCK fault_suite
                       LABELS "slow;fault")
endforeach()

# Fuzz targets (tests/fuzz): scene and domain parsers, and every topic's samples through
# the decoder and the message validators. A clang build with MRTMP_FUZZ=ON makes them
# libFuzzer executables (deploy/fuzz.sh builds and runs them; fuzz_bounded runs each for a
# bounded time). Every build replays the committed corpus (tests/fuzz/corpus/<target>).
set(fuzz_deps_scene mrtmp::common)
set(fuzz_deps_domain mrtmp::task)
set(fuzz_deps_messages mrtmp::wire)
if(MRTMP_FUZZ)
  # The code the fuzz targets reach, instrumented for libFuzzer's coverage.
  foreach(lib mrtmp_idl mrtmp_common mrtmp_wire mrtmp_task)
    target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link)
  endforeach()
endif()
foreach(name scene domain messages)
  if(MRTMP_FUZZ)
    add_executable(mrtmp-fuzz-${name} fuzz/fuzz_${name}.cpp)
    target_compile_options(mrtmp-fuzz-${name} PRIVATE -fsanitize=fuzzer-no-link)
    target_link_options(mrtmp-fuzz-${name} PRIVATE -fsanitize=fuzzer)
    set(fuzz_exe mrtmp-fuzz-${name})
  else()
    add_executable(fuzz-replay-${name} fuzz/fuzz_${name}.cpp fuzz/replay_main.cpp)
    add_test(NAME fuzz_corpus_${name}
             COMMAND fuzz-replay-${name} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/${name})
    set_tests_properties(fuzz_corpus_${name} PROPERTIES LABELS "quick;fuzz")
    set(fuzz_exe fuzz-replay-${name})
  endif()
  target_link_libraries(${fuzz_exe} PRIVATE ${fuzz_deps_${name}})
  mrtmp_warnings(${fuzz_exe})
endforeach()
if(NOT MRTMP_FUZZ)
  # deploy/build.sh builds the libFuzzer executables into build/fuzz before these run. One
  # entry per target and per unit test, so that ctest runs them side by side. Label
  # sanitizer-build: they need build/fuzz or build/tsan (deploy/build.sh test makes those
  # while the other tests run, and runs these after).
  foreach(name scene domain messages)
    add_test(NAME fuzz_bounded_${name} COMMAND ${PROJECT_SOURCE_DIR}/deploy/fuzz.sh run 15 ${name})
    set_tests_properties(fuzz_bounded_${name} PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77
                         LABELS "slow;fuzz;sanitizer-build"
                         ENVIRONMENT "FUZZ_BUILD_DIR=${CMAKE_BINARY_DIR}/fuzz")
  endforeach()
  # The DDS-free unit tests again, from that clang build, under ASan+UBSan, the longest in
  # gtest shards (name:shards:seconds of each there, its COST).
  foreach(unit common:1:5 task:1:1 allocator:1:2 world:2:24 motion:4:10 agents:1:24)
    string(REPLACE ":" ";" unit ${unit})
    list(GET unit 0 name)
    list(GET unit 1 shards)
    list(GET unit 2 cost)
    math(EXPR last "${shards} - 1")
    foreach(shard RANGE ${last})
      set(test asan_ubsan_${name}_test)
      set(env "FUZZ_BUILD_DIR=${CMAKE_BINARY_DIR}/fuzz")
      if(shards GREATER 1)
        set(test ${test}_${shard})
        list(APPEND env "GTEST_TOTAL_SHARDS=${shards}" "GTEST_SHARD_INDEX=${shard}")
      endif()
      add_test(NAME ${test} COMMAND ${PROJECT_SOURCE_DIR}/deploy/fuzz.sh unit ${name}_test)
      set_tests_properties(${test} PROPERTIES TIMEOUT 600 COST ${cost} SKIP_RETURN_CODE 77
                           LABELS "slow;sanitizer;sanitizer-build" ENVIRONMENT "${env}")
    endforeach()
  endforeach()
endif()

# The multi-process tests against roles built with ThreadSanitizer (deploy/tsan.sh;
# deploy/build.sh builds them into build/tsan before the tests). Not in a sanitizer build
# itself: it runs this build's system_test and mrtmp-fault against those roles.
if(NOT MRTMP_SANITIZE AND NOT MRTMP_FUZZ)
  add_test(NAME tsan_multiprocess COMMAND ${PROJECT_SOURCE_DIR}/deploy/tsan.sh run)
  set_tests_properties(tsan_multiprocess PROPERTIES TIMEOUT 1200 COST 300 SKIP_RETURN_CODE 77
                       LABELS "slow;sanitizer;sanitizer-build"
                       ENVIRONMENT "TSAN_BUILD_DIR=${CMAKE_BINARY_DIR}/tsan;BUILD_DIR=${CMAKE_BINARY_DIR}")
endif()

# The installed tree: installed into a fresh prefix, it runs the default scenario, and a
# program of another project builds against find_package(mrtmp) (tests/install).
add_test(NAME install_tree_works
  COMMAND ${PROJECT_SOURCE_DIR}/deploy/run-isolated.sh ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.sh
          ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/install_test
          ${PROJECT_VERSION})
set_tests_properties(install_tree_works PROPERTIES TIMEOUT 600 COST 50 LABELS "slow;install")
# `deploy/build.sh run` installs and builds no test tools (tests/install).
add_test(NAME run_tier_needs_no_test_tools
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/run_tier_test.sh ${PROJECT_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/run_tier_build)
set_tests_properties(run_tier_needs_no_test_tools PROPERTIES TIMEOUT 300 LABELS "quick;install")

# Nothing robot-specific in the roles' code: an arm is its files in deploy/robots.
add_test(NAME code_names_no_robot_model
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/source/robot_agnostic.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(code_names_no_robot_model PROPERTIES LABELS "quick")
