<?xml version="1.0"?>
<!-- The arm of config/robots/mrs_arm_gripper_s.urdf with visuals, for the page's drawing of
     robots from their URDF (tests/web/urdf_visuals.mjs): a cylinder, boxes, a sphere, with
     origins; the wrist's mesh meshes/wrist.stl (a hexagonal prism); and a mesh the page may not
     fetch (outside the scenario's folder). Kinematics as the original. Frames: base_link on the floor, tool0 at the tool
     centre point, x pointing out of the tool. Lengths in metres, masses in kilograms. -->
<robot name="mrs_arm_gripper_s">
  <link name="base_link">
    <inertial><mass value="32.0"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>
    <visual><origin xyz="0 0 0.2"/><geometry><cylinder radius="0.1" length="0.4"/></geometry><material name="slate"><color rgba="0.3 0.35 0.45 1"/></material></visual>
  </link>
  <link name="link_1">
    <inertial><origin xyz="0 0 0.1"/><mass value="20.0"/><inertia ixx="0.5" ixy="0" ixz="0" iyy="0.5" iyz="0" izz="0.5"/></inertial>
    <visual><origin xyz="0.06 0 0"/><geometry><box size="0.2 0.14 0.12"/></geometry></visual>
  </link>
  <link name="link_2">
    <inertial><origin xyz="0 0 0.225"/><mass value="14.4"/><inertia ixx="0.6" ixy="0" ixz="0" iyy="0.6" iyz="0" izz="0.1"/></inertial>
    <visual><origin xyz="0 0 0.225"/><geometry><box size="0.09 0.09 0.45"/></geometry></visual>
  </link>
  <link name="link_3">
    <inertial><origin xyz="0.225 0 0"/><mass value="8.0"/><inertia ixx="0.05" ixy="0" ixz="0" iyy="0.3" iyz="0" izz="0.3"/></inertial>
    <visual><origin xyz="0.225 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.04" length="0.45"/></geometry></visual>
    <visual><origin xyz="0.1 0 0.04"/><geometry><mesh filename="meshes/elbow.dae"/></geometry></visual>
  </link>
  <link name="link_4">
    <inertial><mass value="2.4"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <visual><geometry><sphere radius="0.055"/></geometry></visual>
  </link>
  <link name="link_5">
    <inertial><mass value="1.6"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <visual><geometry><mesh filename="../outside.stl"/></geometry></visual>
  </link>
  <link name="link_6">
    <inertial><mass value="0.8"/><inertia ixx="0.005" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.005"/></inertial>
    <visual><geometry><mesh filename="meshes/wrist.stl" scale="0.8 0.8 0.8"/></geometry><material name="orange"><color rgba="0.95 0.55 0.2 1"/></material></visual>
  </link>
  <link name="tool">
    <inertial><origin xyz="0.075 0 0"/><mass value="1.2"/><inertia ixx="0.005" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.005"/></inertial>
  </link>
  <link name="tool0"/>
  <joint name="joint_1" type="revolute">
    <parent link="base_link"/><child link="link_1"/>
    <origin xyz="0 0 0.40"/><axis xyz="0 0 1"/>
    <limit lower="-2.97" upper="2.97" effort="1000" velocity="2.0"/>
  </joint>
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/><child link="link_2"/>
    <origin xyz="0.12 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1.57" upper="2.36" effort="1000" velocity="2.0"/>
  </joint>
  <joint name="joint_3" type="revolute">
    <parent link="link_2"/><child link="link_3"/>
    <origin xyz="0 0 0.45"/><axis xyz="0 1 0"/>
    <limit lower="-2.62" upper="1.57" effort="600" velocity="2.0"/>
  </joint>
  <joint name="joint_4" type="revolute">
    <parent link="link_3"/><child link="link_4"/>
    <origin xyz="0.45 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-3.14" upper="3.14" effort="200" velocity="3.0"/>
  </joint>
  <joint name="joint_5" type="revolute">
    <parent link="link_4"/><child link="link_5"/>
    <origin xyz="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.09" upper="2.09" effort="200" velocity="3.0"/>
  </joint>
  <joint name="joint_6" type="revolute">
    <parent link="link_5"/><child link="link_6"/>
    <origin xyz="0.08 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-3.14" upper="3.14" effort="100" velocity="4.0"/>
  </joint>
  <joint name="tool_mount" type="fixed">
    <parent link="link_6"/><child link="tool"/>
    <origin xyz="0 0 0"/>
  </joint>
  <joint name="tool_tcp" type="fixed">
    <parent link="tool"/><child link="tool0"/>
    <origin xyz="0.15 0 0"/>
  </joint>
</robot>
