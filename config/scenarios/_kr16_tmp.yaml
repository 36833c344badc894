# The case study of thesis chapter 5 (docs/architecture.md section 2): three robots, two metal parts, an
# obstacle standing on the welding location, a pallet. Only robot_3 can weld. The operator brings
# metal_part_1 and then metal_part_2 to the welding location, and later the welded composite to
# the pallet. The layout is the one docs/robots.md checks by inverse kinematics: metal_part_1 is
# out of robot_1's reach and within robot_2's; metal_part_2 and the obstacle are within robot_1's;
# the welding location is within all three.
#
# Format: docs/scenario-format.md. Check it with `mrs check config/scenarios/weld_cell.yaml`.
scenario: weld_cell
description: Thesis chapter 5 - weld two metal parts past an obstacle, then palletise them.
seed: 1

robots:
  - id: robot_1
    urdf: ../robots/mrs_arm_gripper_s.urdf
    base: {xyz: [0.0, 0.0, 0.0]}
    home: [0.0, -0.2, 0.5, 0.0, 1.2, 0.0]
    tools: [{name: gripper_1, kind: gripper, max_object_m: 0.5}]
    payload_kg: 5
    capabilities: [grasp]
  - id: robot_2
    urdf: /work/shared/data/urdf/kuka_kr16_2.urdf
    base: {xyz: [1.5, 0.35, 0.0]}
    home: [0.0, -1.5708, 1.5708, 0.0, 1.5708, 0.0]
    tools:
      - {name: gripper_2, kind: gripper, max_object_m: 0.5,
         tcp: {xyz: [0, 0, 0.15], rpy: [0, -1.5707963, 0]}}
    payload_kg: 10
    capabilities: [grasp]
  - id: robot_3
    urdf: ../robots/mrs_arm_welder.urdf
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

task_nets: [../nets/metal_part.yaml]
patterns: ../patterns

# The operator (thesis 5.3, 5.4): part 1 to the welding location, then part 2 beside it; once the
# weld is done, the composite to the pallet.
operator_script:
  - {time_s: 1.0, operator: operator_1, event: select, object: metal_part_1}
  - {time_s: 1.5, operator: operator_1, event: drag, object: metal_part_1, to: welding_location, offset_m: [0.08, 0, 0]}
  - {time_s: 2.0, operator: operator_1, event: release, object: metal_part_1}
  - {time_s: 3.0, operator: operator_1, event: select, object: metal_part_2}
  - {time_s: 3.5, operator: operator_1, event: drag, object: metal_part_2, to: welding_location, offset_m: [-0.08, 0, 0]}
  - {time_s: 4.0, operator: operator_1, event: release, object: metal_part_2}
  - {time_s: 60.0, operator: operator_1, event: select, object: metal_part_1+metal_part_2}
  - {time_s: 60.5, operator: operator_1, event: drag, object: metal_part_1+metal_part_2, to: pallet_top}
  - {time_s: 61.0, operator: operator_1, event: release, object: metal_part_1+metal_part_2}
