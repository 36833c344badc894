add_library(mrs_sim
  src/closed_form_ik.cpp
  src/execution.cpp
  src/schedule.cpp
  src/kinematics_cache.cpp
  src/robot_model.cpp
  src/urdf_xml.cpp
  src/time_gate.cpp
  src/weld.cpp
  src/workcell.cpp
  src/world_model.cpp
  src/world_snapshot.cpp)
add_library(mrs::sim ALIAS mrs_sim)
target_include_directories(mrs_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# orocos-kdl has no imported target on Debian: its variables, privately (KDL stays out of our
# public headers).
target_include_directories(mrs_sim SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(mrs_sim
  PUBLIC mrs::core mrs::actors
  PRIVATE PkgConfig::ODE urdfdom::urdfdom_model ${orocos_kdl_LIBRARIES} tinyxml2::tinyxml2 spdlog::spdlog
          mrs::build_flags)
