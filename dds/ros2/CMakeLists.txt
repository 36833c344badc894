# The cell for ROS 2 tools (docs/ros2.md): the session's tf, markers, joint states and operator
# messages over Cyclone DDS, and rosbag2 bags of them in rosbag2's sqlite3 storage (sqlite3's C
# API, Debian's libsqlite3-dev).
find_package(SQLite3 REQUIRED)

# A bag, written and read (no DDS in it).
add_library(mrs_ros2_bag src/bag.cpp)
add_library(mrs::ros2_bag ALIAS mrs_ros2_bag)
target_include_directories(mrs_ros2_bag PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mrs_ros2_bag PUBLIC mrs::core PRIVATE SQLite::SQLite3 yaml-cpp spdlog::spdlog
  mrs::build_flags)

# The session's publisher and recorder.
add_library(mrs_ros2 src/cell_messages.cpp src/cell_publisher.cpp)
add_library(mrs::ros2 ALIAS mrs_ros2)
target_include_directories(mrs_ros2 PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(mrs_ros2 PUBLIC mrs::config mrs::sim mrs::core nlohmann_json::nlohmann_json
  PRIVATE mrs::ros2_bag mrs::dds mrs::dds_types mrs::session_protocol spdlog::spdlog mrs::build_flags)
