# The same AGV with a localizer that is not ideal: noise, latency and odometry drift (seeded).
scene: {name: agv_floor_noise, frame_rate: 100, substeps: 1, seed: 7}
include: [floor.yaml]
devices:
  - type: agv
    name: agv_1
    pose: {xyz: [0, 0, 0]}
    params: {max_speed: [1.0, 0.5, 1.0], max_accel: [0.5, 0.5, 1.0], cmd_timeout: 0.5,
             noise: true, pos_sigma: 0.003, yaw_sigma: 0.002, latency: 0.05}
