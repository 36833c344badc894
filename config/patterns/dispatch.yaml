# Which action pattern plans which task description (the ActionDispatcher, docs/architecture.md section 2.3):
# the first rule whose task, object kind (of the first object) and destination (a location kind
# the object's wireframe lies in) match. Format: docs/patterns.md.
dispatch:
  - task: Weld_Metal_Part
    pattern: weld_objects
    bind:
      ?object_1: task_object(0)
      ?object_2: task_object(1)
  - task: Move_Metal_Part
    kind: composite
    destination: pallet
    pattern: place_on_pallet
    bind:
      ?compound_object: task_object(0)
      ?goal_position: wireframe_pose(task_object(0))
  - task: Move_Metal_Part
    pattern: move_object
    bind:
      ?object: task_object(0)
      ?goal_position: wireframe_pose(task_object(0))
  # Not deduced from the operator: the cell's own. Before a task is planned, a robot that holds
  # an object the task does not need (an obstacle it was carrying away when the task was
  # interrupted) puts it down at the nearest free parking place (docs/patterns.md, "Put_Down").
  - task: Put_Down
    pattern: move_object
    bind:
      ?object: task_object(0)
      ?goal_position: free_places(task_object(0))
