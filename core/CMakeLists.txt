add_library(mrs_core
  src/diagnostics.cpp
  src/escape.cpp
  src/events.cpp
  src/plan.cpp
  src/log.cpp
  src/spelling.cpp
  src/version.cpp
  src/workcell_model.cpp
  src/yaml_reader.cpp)
add_library(mrs::core ALIAS mrs_core)
target_include_directories(mrs_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mrs_core PUBLIC spdlog::spdlog Eigen3::Eigen yaml-cpp nlohmann_json::nlohmann_json
  PRIVATE mrs::build_flags)
target_compile_definitions(mrs_core PRIVATE MRS_VERSION_STRING="${PROJECT_VERSION}")
