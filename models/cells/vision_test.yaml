# A camera over a box, and three places to drop a workpiece: in view, under a cover plate (in
# the frustum but hidden), and beside the box (out of the frustum). The vision rostest.
scene: {name: vision_test, frame_rate: 100, substeps: 5}
include: [../workpieces/types.yaml]

entities:
  - name: floor
    shapes: [{box: [3, 3, 0.1], pose: {xyz: [0, 0, -0.05]}}]
  - name: box
    tags: {color: blue}
    shapes:
      - {box: [0.42, 0.42, 0.01], pose: {xyz: [0, 0, 0.005]}}
      - {box: [0.01, 0.42, 0.12], pose: {xyz: [0.205, 0, 0.06]}}
      - {box: [0.01, 0.42, 0.12], pose: {xyz: [-0.205, 0, 0.06]}}
      - {box: [0.4, 0.01, 0.12], pose: {xyz: [0, 0.205, 0.06]}}
      - {box: [0.4, 0.01, 0.12], pose: {xyz: [0, -0.205, 0.06]}}
  - name: cover                  # a plate on two posts, over one corner of the box
    pose: {xyz: [0.12, 0, 0.06]}
    shapes:
      - {box: [0.14, 0.14, 0.004]}
      - {box: [0.01, 0.01, 0.05], pose: {xyz: [0.06, 0.06, -0.027]}}
      - {box: [0.01, 0.01, 0.05], pose: {xyz: [-0.06, -0.06, -0.027]}}

devices:
  - type: vision_system
    name: cam
    pose: {xyz: [0, 0, 1.0], rpy: [3.14159265, 0, 0]}
    params: {fov_h_deg: 40, fov_v_deg: 40, far: 1.5}
  - type: workpiece_producer
    name: in_view
    pose: {xyz: [-0.08, 0.06, 0.05], rpy: [0, 0, 0.4]}
  - type: workpiece_producer
    name: under_cover
    pose: {xyz: [0.12, 0, 0.025]}
  - type: workpiece_producer
    name: beside
    pose: {xyz: [0.9, 0.2, 0.05]}
