# A robot cell: two arms on pedestals, each with a tray to pick from and a table to place on.
# The low-level controllers listen on UDP 50101 and 50102; motion control runs outside:
#   rosrun emulator emulator models/cells/robot_cell.yaml --start-master
#   rosrun motion_control motion_controller.py _robots:="[{name: robot_1, udp_port: 50101}]"
scene:
  name: robot_cell
  frame_rate: 125          # the robots' control rate: one command per frame
  substeps: 4              # 2 ms physics steps
  tf_rate: 0               # every frame: a listener sees every step of the arms
include: [../workpieces/types.yaml]

entities:
  - name: floor
    shapes: [{box: [6, 6, 0.1], pose: {xyz: [0, 0, -0.05]}}]
    tags: {color: grey}
  - name: pedestal_1
    pose: {xyz: [0, 0, 0.25]}
    shapes: [{box: [0.2, 0.2, 0.5]}]
    tags: {color: darkgrey}
  - name: pick_table_1
    pose: {xyz: [0.5, -0.25, 0.15]}
    shapes: [{box: [0.4, 0.4, 0.3]}]
    tags: {color: brown}
  - name: tray_1                   # inside 0.16 x 0.16 x 0.04, its floor at z = 0.31
    pose: {xyz: [0.5, -0.25, 0.3]}
    tags: {color: blue}
    friction: 0.8
    shapes:
      - {box: [0.18, 0.18, 0.01], pose: {xyz: [0, 0, 0.005]}}
      - {box: [0.18, 0.01, 0.04], pose: {xyz: [0, 0.085, 0.03]}}
      - {box: [0.18, 0.01, 0.04], pose: {xyz: [0, -0.085, 0.03]}}
      - {box: [0.01, 0.16, 0.04], pose: {xyz: [0.085, 0, 0.03]}}
      - {box: [0.01, 0.16, 0.04], pose: {xyz: [-0.085, 0, 0.03]}}
  - name: place_table_1            # its top at z = 0.3
    pose: {xyz: [0.5, 0.3, 0.15]}
    shapes: [{box: [0.3, 0.3, 0.3]}]
    tags: {color: brown}
  - name: pedestal_2
    pose: {xyz: [0, 1.5, 0.25]}
    shapes: [{box: [0.2, 0.2, 0.5]}]
    tags: {color: darkgrey}

devices:
  - type: robot
    name: robot_1
    pose: {xyz: [0, 0, 0.5], rpy: [0, 0, 3.14159265]}   # its workspace towards +x
    params:
      urdf: ../robots/arm5_finger_gripper.urdf
      initial: [0, -1.5708, 1.5708, -1.5708, -1.5708, 0]
      udp_port: 50101
      rtde_port: 30004            # and RTDE, as a UR controller on host 127.0.0.2 would
      rtde_address: 127.0.0.2
  - type: robot
    name: robot_2
    pose: {xyz: [0, 1.5, 0.5], rpy: [0, 0, 3.14159265]}
    params:
      urdf: ../robots/arm5_wide_gripper.urdf
      initial: [0, -1.5708, 1.5708, -1.5708, -1.5708, 0]
      udp_port: 50102
      rtde_port: 30004
      rtde_address: 127.0.0.3
  - type: workpiece_producer
    name: tray_1_feed             # drops workpieces into tray_1 on order
    pose: {xyz: [0.5, -0.25, 0.4]}
    params: {types: [bracket, plate, bent_tube]}
