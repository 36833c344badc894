# Robots across processes over DDS (docs/dds.md). Eclipse Cyclone DDS from Debian
# (cyclonedds-dev; its IDL compiler idlc is in cyclonedds-tools).
find_package(CycloneDDS 0.10 REQUIRED)

# The ROS 2 message types MRS speaks (and MRS's own command and feedback, built of them), written in IDL from the published message definitions,
# under the names ROS 2's DDS middleware uses on the wire (sensor_msgs::msg::dds_::JointState_).
# Final extensibility: XCDR1, as ROS 2 sends them. idlc generates C; it is compiled once here.
set(MRS_IDL_DIR ${CMAKE_CURRENT_SOURCE_DIR}/idl)
set(MRS_IDL_FILES
  ${MRS_IDL_DIR}/builtin_interfaces/msg/Time.idl
  ${MRS_IDL_DIR}/builtin_interfaces/msg/Duration.idl
  ${MRS_IDL_DIR}/std_msgs/msg/Header.idl
  ${MRS_IDL_DIR}/std_msgs/msg/String.idl
  ${MRS_IDL_DIR}/std_msgs/msg/MultiArrayDimension.idl
  ${MRS_IDL_DIR}/std_msgs/msg/MultiArrayLayout.idl
  ${MRS_IDL_DIR}/std_msgs/msg/Float64MultiArray.idl
  ${MRS_IDL_DIR}/sensor_msgs/msg/JointState.idl
  ${MRS_IDL_DIR}/trajectory_msgs/msg/JointTrajectoryPoint.idl
  ${MRS_IDL_DIR}/trajectory_msgs/msg/JointTrajectory.idl
  ${MRS_IDL_DIR}/rosgraph_msgs/msg/Clock.idl
  ${MRS_IDL_DIR}/rmw_dds_common/msg/Gid.idl
  ${MRS_IDL_DIR}/rmw_dds_common/msg/NodeEntitiesInfo.idl
  ${MRS_IDL_DIR}/rmw_dds_common/msg/ParticipantEntitiesInfo.idl
  ${MRS_IDL_DIR}/mrs/msg/Primitive.idl)
# The cell for ROS 2 viewers and bags (docs/ros2.md): tf, markers.
list(APPEND MRS_IDL_FILES
  ${MRS_IDL_DIR}/geometry_msgs/msg/Vector3.idl
  ${MRS_IDL_DIR}/geometry_msgs/msg/Point.idl
  ${MRS_IDL_DIR}/geometry_msgs/msg/Quaternion.idl
  ${MRS_IDL_DIR}/geometry_msgs/msg/Pose.idl
  ${MRS_IDL_DIR}/geometry_msgs/msg/Transform.idl
  ${MRS_IDL_DIR}/geometry_msgs/msg/TransformStamped.idl
  ${MRS_IDL_DIR}/tf2_msgs/msg/TFMessage.idl
  ${MRS_IDL_DIR}/std_msgs/msg/ColorRGBA.idl
  ${MRS_IDL_DIR}/sensor_msgs/msg/CompressedImage.idl
  ${MRS_IDL_DIR}/visualization_msgs/msg/UVCoordinate.idl
  ${MRS_IDL_DIR}/visualization_msgs/msg/MeshFile.idl
  ${MRS_IDL_DIR}/visualization_msgs/msg/Marker.idl
  ${MRS_IDL_DIR}/visualization_msgs/msg/MarkerArray.idl)
idlc_generate(TARGET mrs_dds_idl FILES ${MRS_IDL_FILES} BASE_DIR ${MRS_IDL_DIR}
  INCLUDES ${MRS_IDL_DIR} DEFAULT_EXTENSIBILITY final)
add_library(mrs_dds_types STATIC)
add_library(mrs::dds_types ALIAS mrs_dds_types)
target_link_libraries(mrs_dds_types PRIVATE mrs_dds_idl PUBLIC CycloneDDS::ddsc)
target_include_directories(mrs_dds_types PUBLIC ${CMAKE_CURRENT_BINARY_DIR})

# The drivers, the session's proxies and the in-memory transport: no DDS in them (link.hpp).
add_library(mrs_dds
  src/driver.cpp
  src/memory_link.cpp
  src/proxy.cpp
  src/ros2_control.cpp)
add_library(mrs::dds ALIAS mrs_dds)
target_include_directories(mrs_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mrs_dds PUBLIC mrs::sim mrs::actors mrs::core PRIVATE mrs::build_flags)

# The transport over Cyclone DDS (cyclone_link.hpp): for the command line and the process tests.
add_library(mrs_dds_cyclone src/cyclone_link.cpp src/cyclone_ros2_control.cpp)
add_library(mrs::dds_cyclone ALIAS mrs_dds_cyclone)
target_link_libraries(mrs_dds_cyclone PUBLIC mrs::dds PRIVATE mrs::dds_types mrs::build_flags)
