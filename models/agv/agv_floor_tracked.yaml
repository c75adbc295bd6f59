# One AGV on the floor of floor.yaml with no localizer of its own: a ceiling camera tracks it
# (the paper's LED localization) and its controller fuses that with the AGV's drifting odometry.
# It carries a navigation scanner; a second AGV, guarded by a safety scanner, faces a crate.
scene: {name: agv_floor_tracked, frame_rate: 100, substeps: 1, seed: 3}
include: [floor.yaml]
entities:
  - name: crate
    pose: {xyz: [3.5, 3.0, 0.4]}
    shapes: [{box: [0.6, 0.6, 0.8]}]
devices:
  - type: agv
    name: agv_1
    pose: {xyz: [0, 0, 0]}
    params: {max_speed: [1.0, 0.5, 1.0], max_accel: [0.5, 0.5, 1.0], cmd_timeout: 0.5,
             localizer: false, noise: true, odom_drift: 0.02, odom_yaw_bias: 0.01}
  - type: agv_tracker
    name: ceiling_camera
    pose: {xyz: [1.5, 0, 6]}        # over the middle of the floor, 6 m up
    rate: 10
    params: {fov: [1.0, 0.8], pos_sigma: 0.003, yaw_sigma: 0.002, latency: 0.1,
             calibration: [0.004, -0.003, 0.001]}
  - type: laser_scanner
    name: agv_1_scanner
    pose: {xyz: [0.46, 0, 0.2]}
    rate: 10
    params: {mount: agv_1}
  - type: agv
    name: agv_2
    pose: {xyz: [0, 3.0, 0]}       # facing the crate, 3.5 m ahead of its centre
    params: {max_speed: [1.0, 0.5, 1.0], max_accel: [0.5, 0.5, 1.0], cmd_timeout: 0.5}
  - type: laser_scanner
    name: agv_2_safety
    pose: {xyz: [0.46, 0, 0.2]}
    rate: 20
    params: {guards: agv_2, protective_field: [0.4, 0.7], warning_field: [1.2, 0.8], warning_speed: 0.2}
