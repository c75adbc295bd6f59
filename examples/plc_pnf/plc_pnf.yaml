# The paper's power-and-free scenario (section 5.1.1) with a PLC's view of it: the stops, the
# presence sensor and the chain drive wired to a Modbus TCP server, as a real line's are wired
# to a PLC's IO. plc.py drives it over Modbus only (no ROS).
#   rosrun emulator emulator examples/plc_pnf/plc_pnf.yaml --no-ros --mode realtime --out out/plc_pnf
scene:
  name: plc_pnf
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
        segments:             # a 10 x 4 m loop at 3 m
          - {name: loop, closed: true, points: [[5, 0, 3], [10, 0, 3], [10, 4, 3], [0, 4, 3], [0, 0, 3]]}
      trolleys:
        - {name: t1, at: 6.0}
        - {name: t2, at: 4.5}
  - type: pnf_presence_sensor
    name: sensor_1
    params: {chain: pnf, at: 8.0, length: 0.6}
  - type: pnf_stop
    name: stop_1
    params: {chain: pnf, at: 8.0, sensor: sensor_1}

  # The PLC's IO map. Addresses are the protocol's (0-based): coil 0 is "00001" in a PLC's notation.
  - type: modbus_server
    name: plc_io
    params:
      port: 5020
      points:
        - {device: stop_1, point: block, table: coil, address: 0}
        - {device: stop_1, point: release_one, table: coil, address: 1}
        - {device: stop_1, point: beam_in, table: discrete_input, address: 0}
        - {device: stop_1, point: holding, table: discrete_input, address: 1}
        - {device: sensor_1, point: presence, table: discrete_input, address: 2}
        - {device: pnf, point: speed, table: holding_register, address: 0}          # mm/s (scale 1000)
        - {device: pnf, point: speed_actual, table: input_register, address: 0}     # mm/s
