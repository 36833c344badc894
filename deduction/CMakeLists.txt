add_library(mrs_deduction
  src/deadlock.cpp
  src/deduction_actors.cpp
  src/dot.cpp
  src/net_report.cpp
  src/pnml.cpp
  src/pt_net.cpp
  src/reachability.cpp
  src/state_graph.cpp
  src/task_net.cpp
  src/task_net_yaml.cpp)
add_library(mrs::deduction ALIAS mrs_deduction)
target_include_directories(mrs_deduction PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mrs_deduction
  PUBLIC mrs::core mrs::actors nlohmann_json::nlohmann_json
  PRIVATE tinyxml2::tinyxml2 yaml-cpp spdlog::spdlog mrs::build_flags)
