add_executable(mrs main.cpp nets_command.cpp)
target_link_libraries(mrs PRIVATE mrs::core mrs::deduction CLI11::CLI11 spdlog::spdlog
  mrs::build_flags)
