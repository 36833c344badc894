# The runner is a library so tests and benchmarks run whole scenarios in process.
add_library(mrs_runner runner.cpp)
target_include_directories(mrs_runner PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mrs_runner
  PUBLIC mrs::config mrs::planner mrs::sim mrs::deduction mrs::actors nlohmann_json::nlohmann_json
  PRIVATE spdlog::spdlog mrs::build_flags)

add_executable(mrs main.cpp nets_command.cpp)
target_link_libraries(mrs PRIVATE mrs_runner mrs::core mrs::deduction CLI11::CLI11 spdlog::spdlog
  mrs::build_flags)
target_compile_definitions(mrs PRIVATE MRS_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
