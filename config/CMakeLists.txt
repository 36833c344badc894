add_library(mrs_config src/generate.cpp src/scenario.cpp)
add_library(mrs::config ALIAS mrs_config)
target_include_directories(mrs_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mrs_config
  PUBLIC mrs::core mrs::deduction mrs::planner mrs::sim
  PRIVATE yaml-cpp spdlog::spdlog mrs::build_flags)
