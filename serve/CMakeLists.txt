# `mrs serve`: the operator protocol over WebSocket and the page over HTTP (Boost.Beast, which
# is part of the Boost the project already has; header-only, kept out of the module's header).
add_library(mrs_serve src/counters.cpp src/server.cpp)
add_library(mrs::serve ALIAS mrs_serve)
target_include_directories(mrs_serve PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mrs_serve
  PUBLIC mrs::session mrs::config mrs::sim mrs::core nlohmann_json::nlohmann_json
  PRIVATE Boost::boost Threads::Threads spdlog::spdlog mrs::build_flags)
