# The command line's parser on its own, so that it can be tested and fuzzed without running.
add_library(mrs_cli command_line.cpp ros2_options.cpp)
target_include_directories(mrs_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mrs_cli PUBLIC mrs::config mrs::deduction PRIVATE mrs::core CLI11::CLI11 mrs::build_flags)
target_compile_definitions(mrs_cli PRIVATE MRS_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
  MRS_WEB_ROOT="${PROJECT_SOURCE_DIR}/serve/web")

add_executable(mrs main.cpp nets_command.cpp robot_command.cpp ros2_command.cpp)
target_link_libraries(mrs PRIVATE mrs_cli mrs::serve mrs::session mrs::dds mrs::dds_cyclone mrs::ros2 mrs::ros2_bag mrs::core mrs::deduction spdlog::spdlog
  mrs::build_flags)
