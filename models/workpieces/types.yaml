# The demonstrator's workpiece types. A type is a skin (what rays and pictures see: a mesh or
# shapes) and a body: a compound of convex shapes with mass and friction, borrowed from the
# body pool while the workpiece moves. Meshes: make_meshes.py. Dimensions in metres.
workpiece_types:
  - name: bent_tube          # a 12 mm steel tube, legs of 80 and 60 mm, 20 mm bend radius
    mass: 0.15
    friction: 0.5
    color: green
    pool: 4
    skin:
      - mesh: {file: bent_tube.obj}
    body:
      - capsule: {radius: 0.006, length: 0.068}
        pose: {xyz: [-0.04, 0, 0], rpy: [0, 1.5707963, 0]}
      - capsule: {radius: 0.006, length: 0.0153}
        pose: {xyz: [0.00707, 0.00293, 0], rpy: [0, 1.5707963, 0.3926991]}
      - capsule: {radius: 0.006, length: 0.0153}
        pose: {xyz: [0.01707, 0.01293, 0], rpy: [0, 1.5707963, 1.1780972]}
      - capsule: {radius: 0.006, length: 0.048}
        pose: {xyz: [0.02, 0.05, 0], rpy: [1.5707963, 0, 0]}
  - name: bracket            # an L of two 4 mm steel plates, 60 x 40 and 40 x 40 mm
    mass: 0.08
    friction: 0.6
    color: blue
    pool: 4
    skin:
      - mesh: {file: bracket.obj}
    body:
      - box: [0.06, 0.04, 0.004]
        pose: {xyz: [0, 0, 0.002]}
      - box: [0.004, 0.04, 0.04]
        pose: {xyz: [-0.028, 0, 0.022]}
  - name: plate              # an 80 x 60 x 3 mm aluminium plate
    mass: 0.04
    friction: 0.5
    color: white
    pool: 4
    body:
      - box: [0.08, 0.06, 0.003]
  - name: o_ring             # 30 mm outer diameter, 4 mm cross-section (the paper's feeder part)
    mass: 0.002
    friction: 0.8
    color: black
    pool: 8
    settle: false            # feeder parts in bulk: they stay real dynamic bodies, never frozen for being still
    skin:
      - mesh: {file: o_ring.obj}
    body:                    # eight capsules round the ring
      - capsule: {radius: 0.0020, length: 0.00995}
        pose: {xyz: [0.01110, 0.00460, 0], rpy: [1.570796, 0, 0.392699]}
      - capsule: {radius: 0.0020, length: 0.00995}
        pose: {xyz: [0.00460, 0.01110, 0], rpy: [1.570796, 0, 1.178097]}
      - capsule: {radius: 0.0020, length: 0.00995}
        pose: {xyz: [-0.00460, 0.01110, 0], rpy: [1.570796, 0, 1.963495]}
      - capsule: {radius: 0.0020, length: 0.00995}
        pose: {xyz: [-0.01110, 0.00460, 0], rpy: [1.570796, 0, 2.748894]}
      - capsule: {radius: 0.0020, length: 0.00995}
        pose: {xyz: [-0.01110, -0.00460, 0], rpy: [1.570796, 0, 3.534292]}
      - capsule: {radius: 0.0020, length: 0.00995}
        pose: {xyz: [-0.00460, -0.01110, 0], rpy: [1.570796, 0, 4.319690]}
      - capsule: {radius: 0.0020, length: 0.00995}
        pose: {xyz: [0.00460, -0.01110, 0], rpy: [1.570796, 0, 5.105088]}
      - capsule: {radius: 0.0020, length: 0.00995}
        pose: {xyz: [0.01110, -0.00460, 0], rpy: [1.570796, 0, 5.890486]}
