# A blinker and a tally over a box that falls past it.
# rosrun emulator emulator $(rospack find my_devices)/scenes/lamp_and_tally.yaml --no-ros --mode free --duration 2
scene: {name: lamp_and_tally, frame_rate: 100}
entities:
  - {name: floor, shapes: [{box: [4, 4, 0.1]}], pose: {xyz: [0, 0, -0.05]}}
  - {name: box, body: dynamic, mass: 1, shapes: [{box: [0.1, 0.1, 0.1]}], pose: {xyz: [0, 0, 2]}}
devices:
  - {type: blinker, name: lamp, params: {period: 0.25}}
  - {type: tally, name: tally, pose: {xyz: [0, 0, 0]}, params: {radius: 0.5}}
