add_library(mrs_actors
  src/actor.cpp
  src/cycle_clock.cpp
  src/deterministic_runtime.cpp
  src/thread_pool_runtime.cpp
  src/trace.cpp)
add_library(mrs::actors ALIAS mrs_actors)
target_include_directories(mrs_actors PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mrs_actors
  PUBLIC mrs::core Threads::Threads
  PRIVATE Boost::headers nlohmann_json::nlohmann_json spdlog::spdlog mrs::build_flags)
