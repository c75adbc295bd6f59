# Three AGVs whose trips cross in the middle of the floor, and a fourth parked across agv_a's
# straight line that never moves: the traffic manager's rostest.
scene: {name: agv_crossing, frame_rate: 100, substeps: 1}
entities:
  - name: floor
    shapes: [{box: [14, 14, 0.1], pose: {xyz: [0, 0, -0.05]}}]
    tags: {color: grey}
regions:
  - {name: a_start, pose: {xyz: [-4, 0, 0.002]}, size: [1.2, 0.9, 0.004], tags: {kind: buffer}}
  - {name: a_goal, pose: {xyz: [4, 0, 0.002]}, size: [1.2, 0.9, 0.004], tags: {kind: task}}
  - {name: b_start, pose: {xyz: [0, -4, 0.002], rpy: [0, 0, 1.5707963]}, size: [1.2, 0.9, 0.004], tags: {kind: buffer}}
  - {name: b_goal, pose: {xyz: [0, 4, 0.002], rpy: [0, 0, 1.5707963]}, size: [1.2, 0.9, 0.004], tags: {kind: task}}
  - {name: c_start, pose: {xyz: [-3, 3, 0.002], rpy: [0, 0, -0.7853982]}, size: [1.2, 0.9, 0.004], tags: {kind: buffer}}
  - {name: c_goal, pose: {xyz: [3, -3, 0.002], rpy: [0, 0, -0.7853982]}, size: [1.2, 0.9, 0.004], tags: {kind: task}}
devices:
  - type: floor_map
    name: floor_map
    params: {resolution: 0.05, bounds: [-6.5, -6.5, 6.5, 6.5]}
  - {type: agv, name: agv_a, pose: {xyz: [-4, 0, 0]}}
  - {type: agv, name: agv_b, pose: {xyz: [0, -4, 0], rpy: [0, 0, 1.5707963]}}
  - {type: agv, name: agv_c, pose: {xyz: [-3, 3, 0], rpy: [0, 0, -0.7853982]}}
  - {type: agv, name: agv_d, pose: {xyz: [1.8, 0, 0], rpy: [0, 0, 1.5707963]}}
