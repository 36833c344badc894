add_executable(mrs main.cpp)
target_link_libraries(mrs PRIVATE mrs::core CLI11::CLI11 mrs::build_flags)
