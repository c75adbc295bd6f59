# One AGV on the floor of floor.yaml (a buffer and a task area, a pillar between them).
scene: {name: agv_floor, frame_rate: 100, substeps: 1}
include: [floor.yaml]
devices:
  - type: agv
    name: agv_1
    pose: {xyz: [0, 0, 0]}
    params: {max_speed: [1.0, 0.5, 1.0], max_accel: [0.5, 0.5, 1.0], cmd_timeout: 0.5}
