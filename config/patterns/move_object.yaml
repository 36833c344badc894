# Move an object from where its solid body is to a goal pose (thesis figure 5-3, tables 5-3, 5-4
# and 5-5). Invoked for Move_Metal_Part, by the weld pattern to bring a part into position, and by
# itself to clear a blocked place. Format: docs/patterns.md.
#
# YAML note: a ?variable cannot stand inside [...] or {...}; lists of them are written
# "args: ?a, ?b" and mappings in block style.
pattern: move_object
description: Transport an object from where it is to a goal pose with one gripper robot.

variables:
  - name: ?object
    input: true
  - name: ?goal_position          # one pose, or a set of places to choose from
    input: true
  - name: ?release                # let go at the goal (false: hold it there, e.g. for a weld)
    input: true
    default: true
  - name: ?actual_position
    value: solid_pose(?object)
  - name: ?agent                  # robots reserved by a pattern above are left out
    candidates: robots_with(grasp)
  - name: ?end_effector
    candidates: tools_of(?agent, gripper)
  - name: ?grip_point
    candidates: grip_points(?object)

unary:
  - constraint: IsObjectMovable
    args: ?object
    rule:
      ask_user: "{?object} is part of the cell; move the goal instead"
  - constraint: IsAgentAvailable
    args: ?agent
    rule:
      reassign: ?agent
  - constraint: IsActualPositionFree     # something stands on the object
    args: ?object
    rule:
      invoke: move_object
      bind:
        ?object: blocker_on(?object)
        ?goal_position: free_places(blocker_on(?object))
  - constraint: IsGoalPositionFree       # something stands where it must go
    args: ?object, ?goal_position
    rule:
      invoke: move_object
      bind:
        ?object: blocker_at(?object, ?goal_position)
        ?goal_position: free_places(blocker_at(?object, ?goal_position))

binary:
  - group: ?agent
    constraints:
      - constraint: AgentObject_Suitable
        args: ?agent, ?object
        rule:
          reassign: ?agent
      - constraint: AgentEndEffector_Attached
        args: ?agent, gripper
        rule:
          reassign: ?agent
      - constraint: AgentActualPos_WithinReach
        args: ?agent, ?object, ?grip_point
        rule:
          reassign: ?grip_point, ?agent
      - constraint: AgentGoalPos_WithinReach
        args: ?agent, ?object, ?goal_position, ?grip_point
        rule:
          reassign: ?goal_position, ?grip_point, ?agent
  - group: ?end_effector
    constraints:
      - constraint: EndEffectorObject_Occupied
        args: ?agent, ?object
        rule:
          reassign: ?agent
      - constraint: EndEffectorAgent_Attached
        args: ?end_effector, ?agent
        rule:
          reassign: ?end_effector, ?agent
      - constraint: EndEffectorGripPoint_Suitable
        args: ?agent, ?end_effector, ?object, ?grip_point
        rule:
          reassign: ?grip_point, ?end_effector, ?agent
  - group: ?grip_point
    constraints:
      - constraint: GripPointEndEffector_AllowedPoint
        args: ?object, ?grip_point, ?agent
        rule:
          reassign: ?grip_point, ?agent
      - constraint: GripPointObject_AllowedPoint
        args: ?object, ?grip_point
        rule:
          reassign: ?grip_point
      - constraint: GripPointHeld_Kept           # after an interrupt or a failure: held already
        args: ?agent, ?object, ?grip_point
        rule:
          reassign: ?grip_point
      - constraint: AgentGoalPos_Clear           # two grippers side by side, a torch between
        args: ?agent, ?object, ?goal_position, ?grip_point
        rule:
          reassign: ?grip_point, ?agent
        # Not safety-critical: 0.2 m between tool tips is a planning margin. Without it the
        # simulation still checks every motion for collisions and stops a move that collides.
        bypass: true
        doc: a planning margin between tool tips; execution still checks for collisions

# Each step waits for the one before it, unless it says otherwise.
steps:
  # A robot that already holds the object (an interrupted or repaired plan) goes on from there.
  - id: approach
    robot: ?agent
    do: move_to
    object: ?object
    at: ?actual_position
    grip: ?grip_point
    approach: true
    when: not_held_by(?agent, ?object)
  - robot: ?agent
    do: move_to
    object: ?object
    at: ?actual_position
    grip: ?grip_point
    when: not_held_by(?agent, ?object)
  - robot: ?agent
    do: grasp
    object: ?object
    when: not_held_by(?agent, ?object)
  - robot: ?agent
    do: move_to
    object: ?object
    at: ?actual_position
    grip: ?grip_point
    approach: true
  # The goal may be blocked until a repair has cleared it: only this step waits for that.
  - robot: ?agent
    do: move_to
    object: ?object
    at: ?goal_position
    grip: ?grip_point
    approach: true
    after: repairs:IsGoalPositionFree
  - robot: ?agent
    do: move_to
    object: ?object
    at: ?goal_position
    grip: ?grip_point
  - robot: ?agent
    do: release
    when: ?release
  - robot: ?agent
    do: move_to
    object: ?object
    at: ?goal_position
    grip: ?grip_point
    approach: true
    when: ?release
  - robot: ?agent
    do: move_to
    home: true
    when: ?release
