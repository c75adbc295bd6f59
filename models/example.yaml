# The example scene: a box drops into a bin every two seconds, a presence sensor in the bin sees
# it, and the box is removed again after 1.5 s. A second spawner serves /spawner/spawn.
#   rosrun emulator emulator models/example.yaml --start-master --duration 10 --out out/example
scene:
  name: example
  frame_rate: 100        # frames per second of sim time
  substeps: 5            # ODE steps per frame (2 ms)
  tf_rate: 50
  seed: 1

entities:
  - name: floor
    shapes:
      - box: [10, 10, 0.1]
        pose: {xyz: [0, 0, -0.05]}
    tags: {color: grey}
  - name: bin
    pose: {xyz: [0, 0, 0]}
    tags: {color: blue}
    shapes:      # a compound: floor plate and four walls
      - box: [0.5, 0.5, 0.02]
        pose: {xyz: [0, 0, 0.01]}
      - {box: [0.5, 0.02, 0.25], pose: {xyz: [0, 0.24, 0.125]}}
      - {box: [0.5, 0.02, 0.25], pose: {xyz: [0, -0.24, 0.125]}}
      - {box: [0.02, 0.5, 0.25], pose: {xyz: [0.24, 0, 0.125]}}
      - {box: [0.02, 0.5, 0.25], pose: {xyz: [-0.24, 0, 0.125]}}
  - name: ramp
    pose: {xyz: [1.5, 0, 0.3], rpy: [0, 0.3, 0]}
    shapes:
      - box: [1.0, 0.4, 0.02]
    friction: 0.3
  - name: ball
    body: dynamic
    mass: 0.5
    pose: {xyz: [1.7, 0, 0.8]}
    rolling_friction: 0.01   # a ball with none would roll forever
    shapes:
      - sphere: 0.05
    tags: {color: red}

regions:
  - name: drop_zone
    pose: {xyz: [0, 0, 0.005]}
    size: [0.5, 0.5, 0.01]
    tags: {color: yellow}

devices:
  - type: presence_sensor
    name: bin_sensor
    pose: {xyz: [0, 0, 0.12]}
    params:
      size: [0.44, 0.44, 0.2]
  - type: entity_spawner
    name: dropper
    pose: {xyz: [0, 0, 1.0], rpy: [0.2, 0.1, 0]}
    params:
      rate: 0.5          # one box every 2 s
      lifetime: 1.5      # removed 1.5 s after it was made
      size: [0.1, 0.08, 0.06]
      mass: 0.4
  - type: entity_spawner
    name: spawner
    pose: {xyz: [2, 2, 0.5]}
    params:
      color: green
