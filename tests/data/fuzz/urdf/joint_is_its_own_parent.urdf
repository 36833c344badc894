<?xml version="1.0"?>
<!-- MRS workcell robot "mrs_arm_gripper_m": a generic 6-axis industrial arm with a parallel gripper, written for the
     MRS case study (see docs/robots.md). Frames: base_link on the floor, tool0 at the tool
     centre point, x pointing out of the tool. Lengths in metres, masses in kilograms. -->
<robot name="mrs_arm_gripper_m">
  <link name="base_link">
    <inertial><mass value="40.0"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>
  </link>
  <link name="link_1">
    <inertial><origin xyz="0 0 0.1"/><mass value="25.0"/><inertia ixx="0.5" ixy="0" ixz="0" iyy="0.5" iyz="0" izz="0.5"/></inertial>
  </link>
  <link name="link_2">
    <inertial><origin xyz="0 0 0.3"/><mass value="18.0"/><inertia ixx="0.6" ixy="0" ixz="0" iyy="0.6" iyz="0" izz="0.1"/></inertial>
  </link>
  <link name="link_3">
    <inertial><origin xyz="0.3 0 0"/><mass value="10.0"/><inertia ixx="0.05" ixy="0" ixz="0" iyy="0.3" iyz="0" izz="0.3"/></inertial>
  </link>
  <link name="link_4">
    <inertial><mass value="3.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="link_5">
    <inertial><mass value="2.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="link_6">
    <inertial><mass value="1.0"/><inertia ixx="0.005" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.005"/></inertial>
  </link>
  <link name="tool">
    <inertial><origin xyz="0.075 0 0"/><mass value="1.5"/><inertia ixx="0.005" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.005"/></inertial>
  </link>
  <link name="tool0"/>
  <joint name="joint_1" type="revolute">
    <parent link="base_link"/><child link="link_1"/>
    <origin xyz="0 0 0.45"/><axis xyz="0 0 1"/>
    <limit lower="-2.97" upper="2.97" effort="1000" velocity="1.8"/>
  </joint>
  <joint name="joint_2" type="revolute">
    <parent link="link_2"/><child link="link_2"/>
    <origin xyz="0.15 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1.57" upper="2.36" effort="1000" velocity="1.8"/>
  </joint>
  <joint name="joint_3" type="revolute">
    <parent link="link_2"/><child link="link_3"/>
    <origin xyz="0 0 0.60"/><axis xyz="0 1 0"/>
    <limit lower="-2.62" upper="1.57" effort="600" velocity="1.8"/>
  </joint>
  <joint name="joint_4" type="revolute">
    <parent link="link_3"/><child link="link_4"/>
    <origin xyz="0.60 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-3.14" upper="3.14" effort="200" velocity="2.7"/>
  </joint>
  <joint name="joint_5" type="revolute">
    <parent link="link_4"/><child link="link_5"/>
    <origin xyz="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.09" upper="2.09" effort="200" velocity="2.7"/>
  </joint>
  <joint name="joint_6" type="revolute">
    <parent link="link_5"/><child link="link_6"/>
    <origin xyz="0.10 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-3.14" upper="3.14" effort="100" velocity="3.6"/>
  </joint>
  <joint name="tool_mount" type="fixed">
    <parent link="link_7"/><child link="tool"/>
    <origin xyz="0 0 0"/>
  </joint>
  <joint name="tool_tcp" type="fixed">
    <parent link="tool"/><child link="tool0"/>
    <origin xyz="0.15 0 0"/>
  </joint>
</robot>
