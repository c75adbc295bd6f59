# A small line of one's own for the scenario-test example: a power-and-free loop with three
# trolleys, one stop and the presence sensor just past it.
scene: {name: example_line, frame_rate: 50, substeps: 1}
devices:
  - type: pnf_chain
    name: line
    params:
      speed: 0.4
      dog_pitch: 1.0
      trolley_length: 0.5
      track:
        corner_radius: 0.3
        segments: [{name: loop, closed: true, points: [[1, 0, 2], [8, 0, 2], [8, 3, 2], [0, 3, 2], [0, 0, 2]]}]
      trolleys: [{name: a, at: 3.0}, {name: b, at: 2.0}, {name: c, at: 1.0}]
  - type: pnf_presence_sensor
    name: past_stop
    params: {chain: line, at: 6.2, length: 0.1}
  - type: pnf_stop
    name: stop
    params: {chain: line, at: 6.0, sensor: past_stop, start_blocked: true}
