# The paper's section 5.1.1 scenario: two trolleys approach a power-and-free stop.
#   rosrun emulator emulator models/conveyor/pnf_two_trolleys.yaml --start-master --mode step
scene:
  name: pnf_two_trolleys
  frame_rate: 100
  substeps: 1          # nothing here needs physics substeps
  tf_rate: 20

entities:
  - name: floor
    shapes: [{box: [14, 8, 0.1], pose: {xyz: [5, 2, -0.05]}}]
    tags: {color: grey}

devices:
  - type: pnf_chain
    name: pnf
    params:
      speed: 0.5              # m/s
      dog_pitch: 2.0          # m between pusher dogs
      trolley_length: 0.5
      track:
        corner_radius: 0.5
        segments:             # a 10 x 4 m loop at 3 m; s = 0 at its first point, in the middle of a leg
          - {name: loop, closed: true, points: [[5, 0, 3], [10, 0, 3], [10, 4, 3], [0, 4, 3], [0, 0, 3]]}
      trolleys:
        - {name: t1, at: 6.0}
        - {name: t2, at: 4.5}
      carrier:
        - box: [0.4, 0.05, 0.6]
      carrier_offset: [0, 0, -0.5]
      hooks: [[0.12, 0, -0.3], [-0.12, 0, -0.3]]
  - type: pnf_presence_sensor
    name: sensor_1
    params: {chain: pnf, at: 8.0, length: 0.6}
  - type: pnf_stop
    name: stop_1
    params: {chain: pnf, at: 8.0, sensor: sensor_1}
  - type: pnf_stop
    name: stop_2            # far from the trolleys: holds nothing
    params: {chain: pnf, at: 20.0}
