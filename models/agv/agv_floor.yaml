# One AGV on a floor with a buffer and a task area: the AGV rostest's scene.
scene: {name: agv_floor, frame_rate: 100, substeps: 1}
entities:
  - name: floor
    shapes: [{box: [20, 12, 0.1], pose: {xyz: [0, 0, -0.05]}}]
    tags: {color: grey}
  - name: pillar
    pose: {xyz: [6, 0, 0.5]}
    shapes: [{box: [0.4, 0.4, 1.0]}]
regions:
  - {name: buffer_1, pose: {xyz: [0, 0, 0.002]}, size: [1.2, 0.9, 0.004], tags: {kind: buffer, color: yellow}}
  - {name: task_1, pose: {xyz: [3, 0, 0.002]}, size: [1.2, 0.9, 0.004], tags: {kind: task, color: green}}
devices:
  - type: agv
    name: agv_1
    pose: {xyz: [0, 0, 0]}
    params: {max_speed: [1.0, 0.5, 1.0], max_accel: [0.5, 0.5, 1.0], cmd_timeout: 0.5}
