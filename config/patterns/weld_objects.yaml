# Weld two objects, parts or composites (thesis figure 5-2, tables 5-1, 5-2 and 5-6). The torch
# robot is reserved while the parts are brought into position; a part a robot brought stays in
# its gripper during the weld and is let go after. Format: docs/patterns.md.
pattern: weld_objects
description: Bring two objects to their wireframes and weld them with a torch robot.

variables:
  - name: ?object_1
    input: true
  - name: ?object_2
    input: true
  - name: ?agent
    candidates: robots_with(weld)
  - name: ?end_effector
    candidates: tools_of(?agent, welding_torch)
  - name: ?set_of_welding_spots_1
    value: welding_spots(?object_1)
  - name: ?set_of_welding_spots_2
    value: welding_spots(?object_2)
  - name: ?composite
    value: composite_of(?object_1, ?object_2)

reserve: ?agent

unary:
  - constraint: IsAgentAvailable
    args: ?agent
    rule:
      reassign: ?agent
  - constraint: IsObj_1_InPosition          # the solid part, not its wireframe
    args: ?object_1
    rule:
      invoke: move_object
      bind:
        ?object: ?object_1
        ?goal_position: wireframe_pose(?object_1)
        ?release: false
  - constraint: IsObj_2_InPosition
    args: ?object_2
    rule:
      invoke: move_object
      bind:
        ?object: ?object_2
        ?goal_position: wireframe_pose(?object_2)
        ?release: false

binary:
  - group: ?agent
    constraints:
      - constraint: AgentEndEffector_Attached
        args: ?agent, welding_torch
        rule:
          reassign: ?agent
      - constraint: AgentWeldingSpots_1_Suitable
        args: ?agent, ?end_effector, ?object_1
        rule:
          reassign: ?end_effector, ?agent
      - constraint: AgentWeldingSpots_2_Suitable
        args: ?agent, ?end_effector, ?object_2
        rule:
          reassign: ?end_effector, ?agent
      - constraint: AgentWeldingSpots_1_WithinReach
        args: ?agent, ?object_1
        rule:
          reassign: ?agent
      - constraint: AgentWeldingSpots_2_WithinReach
        args: ?agent, ?object_2
        rule:
          reassign: ?agent
  - group: ?end_effector
    constraints:
      - constraint: EndEffectorAgent_Attached
        args: ?end_effector, ?agent
        rule:
          reassign: ?end_effector, ?agent
  - group: ?set_of_welding_spots_1
    constraints:
      - constraint: Aligned
        args: ?object_1, ?object_2
        rule:
          ask_user: "the welding spots of {?object_1} and {?object_2} do not meet; place the wireframes so that they touch"
  - group: ?set_of_welding_spots_2
    constraints:
      - constraint: Aligned
        args: ?object_2, ?object_1
        rule:
          ask_user: "the welding spots of {?object_2} and {?object_1} do not meet; place the wireframes so that they touch"
      - constraint: Object2Set_Welding_Spots_2_Allowed
        args: ?object_2
        rule:
          ask_user: "{?object_2} has no welding spots"
      - constraint: Object1Object2_Matching
        args: ?object_1, ?object_2
        rule:
          ask_user: "{?object_1} and {?object_2} cannot be welded together"
      - constraint: Object1Set_Welding_Spots_1_Allowed
        args: ?object_1
        rule:
          ask_user: "{?object_1} has no welding spots"

steps:
  # The first step waits for the repairs: the parts brought into position.
  - id: approach
    robot: ?agent
    do: move_to
    object: ?object_1
    other: ?object_2
    weld_point: true
    approach: true
  - id: at_spot
    robot: ?agent
    do: move_to
    object: ?object_1
    other: ?object_2
    weld_point: true
  # The holders hold still while the torch welds; a part that was in place has no holder.
  - id: hold_1
    robot: holder(?object_1)
    do: hold
    duration_s: 2.0
    after: at_spot
  - id: hold_2
    robot: holder(?object_2)
    do: hold
    duration_s: 2.0
    after: at_spot
  - id: weld
    robot: ?agent
    do: weld
    object: ?object_1
    other: ?object_2
    composite: ?composite
    duration_s: 2.0
    after: at_spot
  - robot: ?agent
    do: move_to
    object: ?object_1
    other: ?object_2
    weld_point: true
    approach: true
    after: weld
  - robot: ?agent
    do: move_to
    home: true
  - id: release_1
    robot: holder(?object_1)
    do: release
    after: weld, hold_1
  - id: retreat_1
    robot: holder(?object_1)
    do: move_to
    object: ?object_1
    at: solid_pose(?object_1)
    grip: holder_grip(?object_1)
    approach: true
    after: release_1
  - robot: holder(?object_1)
    do: move_to
    home: true
    after: retreat_1
  - id: release_2
    robot: holder(?object_2)
    do: release
    after: weld, hold_2
  - id: retreat_2
    robot: holder(?object_2)
    do: move_to
    object: ?object_2
    at: solid_pose(?object_2)
    grip: holder_grip(?object_2)
    approach: true
    after: release_2
  - robot: holder(?object_2)
    do: move_to
    home: true
    after: retreat_2
