# The protocol of the live session (operator messages, JSON Lines) apart from the session that
# runs it: the loaders' fuzz targets need only this part.
add_library(mrs_session_protocol
  src/jsonl.cpp
  src/policy_names.cpp
  src/protocol.cpp
  src/scenario_files.cpp)
add_library(mrs::session_protocol ALIAS mrs_session_protocol)
target_include_directories(mrs_session_protocol PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mrs_session_protocol
  PUBLIC mrs::config mrs::planner mrs::sim mrs::dds mrs::core nlohmann_json::nlohmann_json
  PRIVATE mrs::build_flags)

add_library(mrs_session
  src/cell.cpp
  src/collect.cpp
  src/live_feed.cpp
  src/policy.cpp
  src/policy_commands.cpp
  src/report.cpp
  src/script.cpp
  src/session.cpp
  src/session_actor.cpp)
add_library(mrs::session ALIAS mrs_session)
target_include_directories(mrs_session PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mrs_session
  PUBLIC mrs::session_protocol mrs::config mrs::planner mrs::sim mrs::deduction mrs::actors mrs::dds
         mrs::core nlohmann_json::nlohmann_json
  PRIVATE mrs::build_flags)
