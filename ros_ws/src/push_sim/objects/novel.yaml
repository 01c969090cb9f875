# Four novel objects for evaluation: shapes not in train.yaml, none rotationally symmetric with a
# period below 180 degrees, sizes 6-14 cm, heights 3-5 cm, masses 0.2-0.6 kg.
objects:
  - name: u_block
    shape: polygon
    vertices: [[-0.05, -0.04], [0.05, -0.04], [0.05, 0.04], [0.02, 0.04], [0.02, -0.01],
               [-0.02, -0.01], [-0.02, 0.04], [-0.05, 0.04]]
    height: 0.04
    mass: 0.35
    friction: 0.5
    pcom: random
  - name: j_hook
    shape: polygon
    vertices: [[-0.05, -0.04], [0.03, -0.04], [0.03, 0.05], [0.0, 0.05], [0.0, -0.01],
               [-0.05, -0.01]]
    height: 0.035
    mass: 0.3
    friction: 0.45
    pcom: random
  - name: arrow
    shape: polygon
    vertices: [[-0.065, -0.015], [0.02, -0.015], [0.02, -0.035], [0.065, 0.0], [0.02, 0.035],
               [0.02, 0.015], [-0.065, 0.015]]
    height: 0.03
    mass: 0.25
    friction: 0.5
    pcom: random
  - name: half_disk
    shape: polygon
    vertices: [[0.0550, 0.0000], [0.0531, 0.0142], [0.0476, 0.0275], [0.0389, 0.0389],
               [0.0275, 0.0476], [0.0142, 0.0531], [0.0000, 0.0550], [-0.0142, 0.0531],
               [-0.0275, 0.0476], [-0.0389, 0.0389], [-0.0476, 0.0275], [-0.0531, 0.0142],
               [-0.0550, 0.0000]]
    height: 0.045
    mass: 0.5
    friction: 0.4
    pcom: random
