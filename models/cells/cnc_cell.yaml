# A CNC cell of the demonstrator: a CNC machine drops into the near box of a turntable; the
# turntable turns the box to the robot side, where a camera looks into it.
#   rosrun emulator emulator models/cells/cnc_cell.yaml --start-master
scene:
  name: cnc_cell
  frame_rate: 100
  substeps: 5
include: [../workpieces/types.yaml]

entities:
  - name: floor
    shapes: [{box: [4, 4, 0.1], pose: {xyz: [0, 0, -0.05]}}]
    tags: {color: grey}
  - name: cnc_1_housing            # the machine itself, beside its outlet
    pose: {xyz: [0.95, 0, 0.6]}
    shapes: [{box: [0.6, 0.8, 1.2]}]
    tags: {color: white}
  - name: table_stand
    pose: {xyz: [0, 0, 0.23]}
    shapes: [{cylinder: {radius: 0.1, length: 0.46}}]

devices:
  - type: turntable
    name: tt_1                     # box_a starts under the outlet (+x), box_b at the robot (-x)
    pose: {xyz: [0, 0, 0.5]}
    params: {radius: 0.35, box_size: [0.3, 0.3, 0.15], speed: 1.0}
  - type: cnc_machine
    name: cnc_1
    pose: {xyz: [0.35, 0, 0.85]}   # the outlet, 0.34 m above box_a's floor
    params: {machining_time: 2.0, types: [bent_tube, bracket, plate]}
  - type: vision_system
    name: cam_1                    # over box_b, looking down (optical z along -z)
    pose: {xyz: [-0.35, 0, 1.3], rpy: [3.14159265, 0, 0]}
    params: {fov_h_deg: 40, fov_v_deg: 40, far: 1.2}
