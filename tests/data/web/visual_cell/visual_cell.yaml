# The case study's cell with robot_1 drawn from a URDF that has visuals (visual_arm.urdf: boxes,
# cylinders, a sphere and the STL mesh meshes/wrist.stl; and ../outside.stl, a mesh outside this
# folder that `mrs serve` does not serve), for the page's drawing of robots
# (tests/web/urdf_visuals.mjs). robot_2 and robot_3 have URDFs without visuals: the page draws
# them as capsules. The rest is config/scenarios/weld_cell.yaml without its script.
scenario: visual_cell
description: The case study with robot_1 drawn from its URDF visuals.
seed: 1

robots:
  - id: robot_1
    urdf: visual_arm.urdf
    base: {xyz: [0.0, 0.0, 0.0]}
    home: [0.0, -0.2, 0.5, 0.0, 1.2, 0.0]
    tools: [{name: gripper_1, kind: gripper, max_object_m: 0.5}]
    payload_kg: 5
    capabilities: [grasp]
  - id: robot_2
    urdf: ../../../../config/robots/mrs_arm_gripper_m.urdf
    base: {xyz: [1.5, 0.35, 0.0]}
    home: [0.0, -0.2, 0.5, 0.0, 1.2, 0.0]
    tools: [{name: gripper_2, kind: gripper, max_object_m: 0.5}]
    payload_kg: 10
    capabilities: [grasp]
  - id: robot_3
    urdf: ../../../../config/robots/mrs_arm_welder.urdf
    base: {xyz: [0.8, 1.1, 0.0]}
    home: [-1.57, -0.2, 0.5, 0.0, 1.2, 0.0]
    tools: [{name: torch, kind: welding_torch, processes: [arc]}]
    payload_kg: 2
    capabilities: [weld]

objects:
  - id: metal_part_1
    kind: metal_part
    size_m: [0.16, 0.08, 0.08]
    mass_kg: 1.5
    pose: {xyz: [2.2, -0.4, 0.04]}
    grip_points:
      - {name: east_top, xyz: [0.04, 0, 0.04], approach: down, tools: [gripper]}
      - {name: west_top, xyz: [-0.04, 0, 0.04], approach: down, tools: [gripper]}
    welding_spots:
      - {name: west_edge, xyz: [-0.08, 0, 0.04], process: arc}
      - {name: east_edge, xyz: [0.08, 0, 0.04], process: arc}
  - id: metal_part_2
    kind: metal_part
    size_m: [0.16, 0.08, 0.08]
    mass_kg: 1.5
    pose: {xyz: [0.3, -0.7, 0.04]}
    grip_points:
      - {name: east_top, xyz: [0.04, 0, 0.04], approach: down, tools: [gripper]}
      - {name: west_top, xyz: [-0.04, 0, 0.04], approach: down, tools: [gripper]}
    welding_spots:
      - {name: west_edge, xyz: [-0.08, 0, 0.04], process: arc}
      - {name: east_edge, xyz: [0.08, 0, 0.04], process: arc}
  - id: obstacle
    kind: obstacle
    size_m: [0.12, 0.12, 0.12]
    mass_kg: 0.8
    pose: {xyz: [0.8, 0.0, 0.06]}
    grip_points: [{name: top, xyz: [0, 0, 0.06], approach: down}]
  - id: pallet
    kind: pallet
    fixed: true
    size_m: [0.4, 0.4, 0.05]
    mass_kg: 5
    pose: {xyz: [0.2, 0.8, 0.025]}

locations:
  - {name: welding_location, kind: welding, at: [0.8, 0.0, 0.0], size_m: [0.3, 0.3, 0.2]}
  - {name: pallet_top, kind: pallet, at: [0.2, 0.8, 0.05], size_m: [0.4, 0.4, 0.2]}
  - {name: parking_1, kind: parking, at: [1.2, -0.6, 0.0], size_m: [0.2, 0.2, 0.2]}
  - {name: parking_2, kind: parking, at: [0.35, 0.45, 0.0], size_m: [0.2, 0.2, 0.2]}

task_nets: [../../../../config/nets/metal_part.yaml]
patterns: ../../../../config/patterns

# No script: the page acts (mrs serve does not play it anyway).
operator_script: []
