# mrtmp::common: scene model and formats, geometry, robot descriptions, configuration,
# logging, the process skeleton and the DDS helpers. Uses nothing else of ours.
add_library(mrtmp_common
  src/dds.cpp
  src/domain_lock.cpp
  src/error.cpp
  src/geometry.cpp
  src/logging.cpp
  src/paths.cpp
  src/process.cpp
  src/report.cpp
  src/robot_description.cpp
  src/scene.cpp
  src/scene_generator.cpp
  src/scene_io.cpp
  src/yaml_field.cpp)
add_library(mrtmp::common ALIAS mrtmp_common)
target_include_directories(mrtmp_common PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(mrtmp_common
  PUBLIC fastrtps fastcdr Eigen3::Eigen yaml-cpp spdlog::spdlog fmt::fmt urdfdom::urdfdom_model
    nlohmann_json::nlohmann_json
  CLI11::CLI11)
target_compile_definitions(mrtmp_common PRIVATE
  MRTMP_SOURCE_DATA_DIR="${PROJECT_SOURCE_DIR}/deploy")
mrtmp_warnings(mrtmp_common)

if(MRTMP_BUILD_TESTS)
  add_subdirectory(test)
endif()
