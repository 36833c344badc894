add_library(mrs_planner
  src/library.cpp
  src/library_functions.cpp
  src/cell_checks.cpp
  src/reach_checks.cpp
  src/weld_checks.cpp
  src/pattern.cpp
  src/plan_json.cpp
  src/planner_actors.cpp
  src/projection.cpp
  src/solver.cpp
  src/engine.cpp
  src/first_answer.cpp
  src/branch_and_bound.cpp
  src/plan_steps.cpp
  src/put_downs.cpp
  src/causal.cpp
  src/validate.cpp
  src/arms.cpp
  src/value.cpp)
add_library(mrs::planner ALIAS mrs_planner)
target_include_directories(mrs_planner PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mrs_planner
  PUBLIC mrs::core mrs::actors nlohmann_json::nlohmann_json
  PRIVATE yaml-cpp spdlog::spdlog mrs::build_flags)
