# mrtmp::common: scene model and formats, geometry, robot descriptions, configuration,
# logging, the process skeleton and the DDS helpers. Uses nothing else of ours.
mrtmp_library(common
  SOURCES src/arm_command.cpp src/dds.cpp src/domain_lock.cpp src/error.cpp src/geometry.cpp src/joint_spline.cpp src/journal.cpp src/logging.cpp
          src/paths.cpp src/process.cpp src/report.cpp src/robot_description.cpp src/robot_model.cpp src/run_messages.cpp src/scene.cpp
          src/scene_generator.cpp src/scene_io.cpp src/srdf.cpp src/trace.cpp src/yaml_field.cpp
  DEPS fastrtps fastcdr Eigen3::Eigen yaml-cpp spdlog::spdlog fmt::fmt urdfdom::urdfdom_model
       nlohmann_json::nlohmann_json CLI11::CLI11 tinyxml2::tinyxml2)
target_compile_definitions(mrtmp_common PRIVATE MRTMP_SOURCE_DATA_DIR="${PROJECT_SOURCE_DIR}/deploy"
                                                 MRTMP_VERSION="${PROJECT_VERSION}")

if(MRTMP_BUILD_TESTS)
  add_subdirectory(test)
endif()
