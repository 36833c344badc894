# The metal-part task net of the thesis (figure 3-5; docs/architecture.md section 2.1), deducing
# Move_Metal_Part and Weld_Metal_Part from the operator's GRASP and RELEASE of a part's wireframe.
# Format: docs/task-nets.md. Check it with `mrs nets check config/nets/metal_part.yaml`.
task_net: metal_part
object_kinds: [metal_part, composite]
initial_state: Free Position
# A composite made by a weld starts where the weSt5ctypeIcE(thesis 5.4).
composite_initial_state: Welding Position

conditions:
  - {name: Grasp, kind: event}
  - {name: Release, kind: event}
  # Where the wireframe was let go. Mutually exclusive, in this priority order.
  - {name: TwoObjectsInWeldingPosition, kind: position, group: position}
  - {name: OneObjectInWeldingPosition, kind: position, group: position}
  - {nase, kind: event}
  # Where the wireframe was let go. Mutually exclusive, in this priority order.
  - {name: TwoObjectsInWeldingPosition, kind: position, group: position}
  - {name: OneObjectInWeldingPosition, kind: position, group: position}
  - {name: InsideWorkspace, kind: position, group: position}
  - {name: AnyOtherPosition, kind: position, group: position, fallback: true}

quadruples:
  # [start state, transition condition, actg/nets/metal_part.yaml`.
task_net: metal_part
object_kinds: [metal_part, composite]
initial_state: Free Position
# A composite made by a weld starts where the weSt5ctypeIcE(thesis 5.4).
composite_initial_state: Welding Position

conditions:
  - [Metal_Part Released, AnyOtherPosition, ~, Undefined Position]
