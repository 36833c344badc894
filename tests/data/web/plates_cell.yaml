# A cell laid out unlike the case study, for the page's snapping (tests/web/snap_second_cell.mjs):
# two flat plates whose welding spots are on their long north and south edges, a bench to weld
# them on away from where the case study welds, and no obstacle. Nothing in the page knows these
# names: what it snaps to comes from this file, through the welcome.
scenario: plates_cell
description: Two plates welded edge to edge on a bench.
seed: 3

robots:
  - id: holder_west
    urdf: ../../../config/robots/mrs_arm_gripper_s.urdf
    base: {xyz: [0.0, 0.0, 0.0]}
    home: [0.0, -0.2, 0.5, 0.0, 1.2, 0.0]
    tools: [{name: gripper_w, kind: gripper, max_object_m: 0.5}]
    payload_kg: 5
    capabilities: [grasp]
  - id: holder_east
    urdf: ../../../config/robots/mrs_arm_gripper_m.urdf
    base: {xyz: [1.5, 0.35, 0.0]}
    home: [0.0, -0.2, 0.5, 0.0, 1.2, 0.0]
    tools: [{name: gripper_e, kind: gripper, max_object_m: 0.5}]
    payload_kg: 10
    capabilities: [grasp]
  - id: welder
    urdf: ../../../config/robots/mrs_arm_welder.urdf
    base: {xyz: [0.8, 1.1, 0.0]}
    home: [-1.57, -0.2, 0.5, 0.0, 1.2, 0.0]
    tools: [{name: torch, kind: welding_torch, processes: [arc]}]
    payload_kg: 2
    capabilities: [weld]

objects:
  - id: plate_a
    kind: metal_part
    size_m: [0.3, 0.1, 0.03]
    mass_kg: 1.0
    pose: {xyz: [1.9, -0.3, 0.015]}
    grip_points:
      - {name: east_end, xyz: [0.12, 0, 0.015], approach: down, tools: [gripper]}
      - {name: west_end, xyz: [-0.12, 0, 0.015], approach: down, tools: [gripper]}
    welding_spots:
      - {name: north_seam, xyz: [0, 0.05, 0.015], process: arc}
      - {name: south_seam, xyz: [0, -0.05, 0.015], process: arc}
  - id: plate_b
    kind: metal_part
    size_m: [0.3, 0.1, 0.03]
    mass_kg: 1.0
    pose: {xyz: [0.35, -0.55, 0.015]}
    grip_points:
      - {name: east_end, xyz: [0.12, 0, 0.015], approach: down, tools: [gripper]}
      - {name: west_end, xyz: [-0.12, 0, 0.015], approach: down, tools: [gripper]}
    welding_spots:
      - {name: north_seam, xyz: [0, 0.05, 0.015], process: arc}
      - {name: south_seam, xyz: [0, -0.05, 0.015], process: arc}

locations:
  - {name: bench, kind: welding, at: [0.75, 0.05, 0.0], size_m: [0.4, 0.4, 0.2]}
  - {name: shelf, kind: parking, at: [1.2, -0.6, 0.0], size_m: [0.25, 0.25, 0.2]}

task_nets: [../../../config/nets/metal_part.yaml]
patterns: ../../../config/patterns

# The operator (what the browser test does with the mouse): plate_a to the bench's centre, then
# plate_b along its north edge.
operator_script:
  - {time_s: 1.0, operator: operator_1, event: select, object: plate_a}
  - {time_s: 1.5, operator: operator_1, event: drag, object: plate_a, to: bench}
  - {time_s: 2.0, operator: operator_1, event: release, object: plate_a}
  - {time_s: 3.0, operator: operator_1, event: select, object: plate_b}
  - {time_s: 3.5, operator: operator_1, event: drag, object: plate_b, to: bench, offset_m: [0, 0.1, 0]}
  - {time_s: 4.0, operator: operator_1, event: release, object: plate_b}
