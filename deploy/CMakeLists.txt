# deploy/: how the roles are launched. mrtmp::deploy (the supervisor and the launcher,
# no DDS), the `mrtmp` executable, QoS profiles, robot descriptions, scenes and scripts.
mrtmp_library(deploy SOURCES src/deployment.cpp src/launcher.cpp src/replay_page.cpp src/run_report.cpp src/restart_policy.cpp src/supervisor.cpp
              DEPS mrtmp::common)
# mrtmp::idl only for the list of topic names, to check their QoS profiles before a run.
target_link_libraries(mrtmp_deploy PRIVATE mrtmp::idl)

# add-targets is a DDS client of the allocator.
# `mrtmp scene check --reach` asks the agents' feasibility oracle (no DDS).
mrtmp_executable(mrtmp SOURCES src/main.cpp src/add_targets.cpp
                 DEPS mrtmp::deploy mrtmp::idl mrtmp::wire mrtmp::agents)
# The launcher starts the roles from its own directory.
add_dependencies(mrtmp mrtmp-world mrtmp-allocator mrtmp-agent)

install(DIRECTORY domains hosts qos robots scenes security DESTINATION ${CMAKE_INSTALL_DATADIR}/mrtmp
        USE_SOURCE_PERMISSIONS)

# The replay viewer (`mrtmp view`): three.js from npm, pinned by package-lock.json, bundled
# with esbuild into one script that each page inlines, so a page needs no network.
set(viewer_dir ${CMAKE_CURRENT_BINARY_DIR}/viewer)
target_compile_definitions(mrtmp_deploy PRIVATE MRTMP_BUILD_VIEWER_DIR="${viewer_dir}")
if(MRTMP_BUILD_VIEWER)
find_program(NPM npm REQUIRED)
set(viewer_sources ${CMAKE_CURRENT_SOURCE_DIR}/viewer/src/viewer.js
                   ${CMAKE_CURRENT_SOURCE_DIR}/viewer/src/replay.js)
add_custom_command(
  OUTPUT ${viewer_dir}/node_modules/.package-lock.json
  COMMAND ${CMAKE_COMMAND} -E make_directory ${viewer_dir}
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/viewer/package.json
          ${CMAKE_CURRENT_SOURCE_DIR}/viewer/package-lock.json ${viewer_dir}
  COMMAND ${NPM} ci --no-audit --no-fund --loglevel=error
  WORKING_DIRECTORY ${viewer_dir}
  DEPENDS viewer/package.json viewer/package-lock.json
  COMMENT "npm ci: three.js and esbuild for the replay viewer")
add_custom_command(
  OUTPUT ${viewer_dir}/viewer.js ${viewer_dir}/page.html
  COMMAND ${CMAKE_COMMAND} -E make_directory ${viewer_dir}/src
  COMMAND ${CMAKE_COMMAND} -E copy ${viewer_sources} ${viewer_dir}/src/
  COMMAND ${viewer_dir}/node_modules/.bin/esbuild ${viewer_dir}/src/viewer.js --bundle --minify
          --format=iife --target=es2020 --legal-comments=eof --log-level=warning
          --outfile=${viewer_dir}/viewer.js
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/viewer/page.html ${viewer_dir}/page.html
  DEPENDS ${viewer_dir}/node_modules/.package-lock.json ${viewer_sources} viewer/page.html
  COMMENT "esbuild: the replay viewer's bundle")
add_custom_target(mrtmp-viewer ALL DEPENDS ${viewer_dir}/viewer.js ${viewer_dir}/page.html)
add_dependencies(mrtmp mrtmp-viewer)
install(FILES ${viewer_dir}/viewer.js ${viewer_dir}/page.html
        DESTINATION ${CMAKE_INSTALL_DATADIR}/mrtmp/viewer)
endif()

if(MRTMP_BUILD_TESTS)
  mrtmp_test(deploy_test SOURCES test/supervisor_test.cpp test/deployment_test.cpp test/restart_policy_test.cpp
             test/replay_page_test.cpp test/run_report_test.cpp DEPS mrtmp::deploy)
  if(MRTMP_BUILD_VIEWER)
    add_dependencies(deploy_test mrtmp-viewer)
    target_compile_definitions(deploy_test PRIVATE MRTMP_HAVE_VIEWER=1)
  endif()
endif()
