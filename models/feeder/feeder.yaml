# The vibrating feeder of the paper's section 6.4: O-rings produced at the feed end hop along a
# vibrating plate between inclined low-friction sides and fall into a consumer box at the far
# end; two barriers can slide into the flow and make pockets where they pile up.
#   rosrun emulator emulator models/feeder/feeder.yaml --start-master
#   rostopic pub /ring_producer/set_rate std_msgs/Float64 "data: 10"
#   rosservice call /barrier_1/insert "data: true"
scene:
  name: feeder
  frame_rate: 100          # the plate toggles between its two poses every frame (50 Hz)
  substeps: 5              # 2 ms physics steps: an O-ring's 4 mm section moves < 1 mm a step
  max_contacts: 4          # capsule pairs make one or two contacts; four is plenty
  solver_iterations: 20
include: [../workpieces/types.yaml]

entities:
  - name: floor
    shapes: [{box: [4, 3, 0.1], pose: {xyz: [0, 0, -0.05]}}]
    tags: {color: grey}
  - name: feeder_stand
    pose: {xyz: [0.6, 0, 0.395]}
    shapes: [{box: [1.0, 0.15, 0.77]}]
    tags: {color: darkgrey}

devices:
  - type: feeder
    name: feeder_1             # the plate's top at z = 0.8, from x = 0 to 1.2
    pose: {xyz: [0, 0, 0.8]}
    params: {length: 1.2, width: 0.2, amplitude: 0.001}
  - type: feeder_barrier
    name: barrier_1
    pose: {xyz: [0.45, 0, 0.8005]}
    params: {size: [0.004, 0.29, 0.05]}
  - type: feeder_barrier
    name: barrier_2
    pose: {xyz: [0.85, 0, 0.8005]}
    params: {size: [0.004, 0.29, 0.05]}
  - type: workpiece_producer
    name: ring_producer          # drops O-rings onto the feed end
    pose: {xyz: [0.08, 0, 0.83]}
    params: {type: o_ring, rate: 2.0, clearance: 0.02}
  - type: workpiece_consumer
    name: ring_box               # under the far end, where the rings drop off
    pose: {xyz: [1.3, 0, 0.45]}
    params: {size: [0.36, 0.4, 0.3]}
