# Place a composite on the pallet (thesis figure 5-4, tables 5-7, 5-8 and 5-9).
# Format: docs/patterns.md.
pattern: place_on_pallet
description: Carry a welded composite to where its wireframe lies on the pallet.

variables:
  - name: ?compound_object
    input: true
  - name: ?goal_position
    input: true
  - name: ?pallet
    value: location_at(pallet, ?goal_position)
  - name: ?actual_position
    value: solid_pose(?compound_object)
  - name: ?agent
    candidates: robots_with(grasp)
  - name: ?end_effector
    candidates: tools_of(?agent, gripper)
  - name: ?grip_point
    candidates: grip_points(?compound_object)

unary:
  - constraint: IsAgentAvailable
    args: ?agent
    rule:
      reassign: ?agent
  - constraint: IsActualPositionFree
    args: ?compound_object
    rule:
      invoke: move_object
      bind:
        ?object: blocker_on(?compound_object)
        ?goal_position: free_places(blocker_on(?compound_object))
  - constraint: IsCompound_Safe
    args: ?compound_object
    rule:
      ask_user: "{?compound_object} is not a welded composite; check the weld"
  - constraint: IsPallet_InPosition
    args: ?goal_position, ?pallet
    rule:
      ask_user: "the wireframe of {?compound_object} is not on {?pallet}"
  - constraint: IsPalletFree
    args: ?compound_object, ?pallet
    rule:
      invoke: move_object
      bind:
        ?object: blocker_in(?compound_object, ?pallet)
        ?goal_position: free_places(blocker_in(?compound_object, ?pallet))

binary:
  - group: ?agent
    constraints:
      - constraint: AgentCompound_CanCarry
        args: ?agent, ?compound_object
        rule:
          reassign: ?agent
      - constraint: AgentEndEffector_Attached
        args: ?agent, gripper
        rule:
          reassign: ?agent
      - constraint: AgentCompound_Safe
        args: ?agent, ?end_effector, ?compound_object
        rule:
          reassign: ?end_effector, ?agent
      - constraint: AgentActualPos_WithinReach
        args: ?agent, ?compound_object, ?grip_point
        rule:
          reassign: ?grip_point, ?agent
      - constraint: AgentPallet_WithinReach
        args: ?agent, ?compound_object, ?goal_position, ?grip_point
        rule:
          reassign: ?grip_point, ?agent
  - group: ?end_effector
    constraints:
      - constraint: EndEffectorObject_Occupied
        args: ?agent, ?compound_object
        rule:
          reassign: ?agent
      - constraint: EndEffectorAgent_Attached
        args: ?end_effector, ?agent
        rule:
          reassign: ?end_effector, ?agent
      - constraint: EndEffectorGripPoint_Suitable
        args: ?agent, ?end_effector, ?compound_object, ?grip_point
        rule:
          reassign: ?grip_point, ?end_effector, ?agent
  - group: ?grip_point
    constraints:
      - constraint: GripPointEndEffector_Suitable
        args: ?compound_object, ?grip_point, ?agent
        rule:
          reassign: ?grip_point, ?agent
      - constraint: GripPointObject_AllowedPoint
        args: ?compound_object, ?grip_point
        rule:
          reassign: ?grip_point
      - constraint: GripPointHeld_Kept           # a holder since the weld keeps its grip
        args: ?agent, ?compound_object, ?grip_point
        rule:
          reassign: ?grip_point

# A robot that already holds the composite (it held a part for the weld and was stopped before
# it let go) may carry it from there (thesis 5.5): the search takes it when that is cheaper.
# Whoever else still holds it lets go first, "in time", and gets clear; the carrier waits only
# for the letting go. Steps of a robot that is none (nobody else holds it) are left out.
steps:
  - id: let_go_1
    robot: other_holder(?compound_object, ?agent, 1)
    do: release
  - robot: other_holder(?compound_object, ?agent, 1)
    do: move_to
    object: ?compound_object
    at: ?actual_position
    grip: held_grip(other_holder(?compound_object, ?agent, 1))
    approach: true
    after: let_go_1
  - robot: other_holder(?compound_object, ?agent, 1)
    do: move_to
    home: true
  - id: let_go_2
    robot: other_holder(?compound_object, ?agent, 2)
    do: release
  - robot: other_holder(?compound_object, ?agent, 2)
    do: move_to
    object: ?compound_object
    at: ?actual_position
    grip: held_grip(other_holder(?compound_object, ?agent, 2))
    approach: true
    after: let_go_2
  - robot: other_holder(?compound_object, ?agent, 2)
    do: move_to
    home: true
  - id: reach
    robot: ?agent
    do: move_to
    object: ?compound_object
    at: ?actual_position
    grip: ?grip_point
    approach: true
    when: not_held_by(?agent, ?compound_object)
    after: let_go_1, let_go_2, repairs:IsActualPositionFree
  - robot: ?agent
    do: move_to
    object: ?compound_object
    at: ?actual_position
    grip: ?grip_point
    when: not_held_by(?agent, ?compound_object)
  - id: take
    robot: ?agent
    do: grasp
    object: ?compound_object
    when: not_held_by(?agent, ?compound_object)
  - robot: ?agent
    do: move_to
    object: ?compound_object
    at: ?actual_position
    grip: ?grip_point
    approach: true
    after: take, let_go_1, let_go_2, repairs:IsActualPositionFree
  - robot: ?agent
    do: move_to
    object: ?compound_object
    at: ?goal_position
    grip: ?grip_point
    approach: true
    after: repairs:IsPalletFree
  - robot: ?agent
    do: move_to
    object: ?compound_object
    at: ?goal_position
    grip: ?grip_point
  - robot: ?agent
    do: release
  - robot: ?agent
    do: move_to
    object: ?compound_object
    at: ?goal_position
    grip: ?grip_point
    approach: true
  - robot: ?agent
    do: move_to
    home: true
