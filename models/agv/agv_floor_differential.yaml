# A differential-drive AGV (no sideways motion) on the floor of floor.yaml: planned with
# Reeds-Shepp curves, driven by path_follower.py with _drive:=differential.
scene: {name: agv_floor_differential, frame_rate: 100, substeps: 1}
include: [floor.yaml]
devices:
  - type: agv
    name: agv_1
    pose: {xyz: [0, 0, 0]}
    params: {drive: differential, max_speed: [1.0, 0.5, 1.0], max_accel: [0.5, 0.5, 1.0], cmd_timeout: 0.5}
