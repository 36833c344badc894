add_library(mrs_session
  src/policy.cpp
  src/jsonl.cpp
  src/protocol.cpp
  src/report.cpp
  src/session.cpp
  src/session_actor.cpp)
add_library(mrs::session ALIAS mrs_session)
target_include_directories(mrs_session PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mrs_session
  PUBLIC mrs::config mrs::planner mrs::sim mrs::deduction mrs::actors mrs::core
         nlohmann_json::nlohmann_json
  PRIVATE mrs::build_flags)
