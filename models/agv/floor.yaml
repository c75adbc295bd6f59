# The floor of the AGV scenes: a buffer and a task area with a pillar between them, and the
# floor map that planners read. Included by agv_floor.yaml and agv_floor_noise.yaml.
entities:
  - name: floor
    shapes: [{box: [20, 12, 0.1], pose: {xyz: [0, 0, -0.05]}}]
    tags: {color: grey}
  - name: pillar                   # right between the two areas: a path must go round it
    pose: {xyz: [1.5, 0, 0.5]}
    shapes: [{box: [0.6, 1.2, 1.0]}]
regions:
  - {name: buffer_1, pose: {xyz: [0, 0, 0.002]}, size: [1.2, 0.9, 0.004], tags: {kind: buffer, color: yellow}}
  - {name: task_1, pose: {xyz: [3, 0, 0.002]}, size: [1.2, 0.9, 0.004], tags: {kind: task, color: green}}
devices:
  - type: floor_map
    name: floor_map
    params: {resolution: 0.05, bounds: [-5, -4, 8, 4]}
