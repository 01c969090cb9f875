# Ten validation objects for TUNING the planner (thresholds, hyper-parameters): shapes of this
# project's own, in neither train.yaml nor novel.yaml. Never reported as results. Sizes 7-14 cm,
# heights 3-5 cm, masses 0.2-0.6 kg, like the other libraries.
objects:
  - name: iso_triangle
    shape: polygon
    vertices: [[-0.05, -0.035], [0.05, -0.035], [0.0, 0.06]]
    height: 0.035
    mass: 0.3
    friction: 0.5
    pcom: random
  - name: thin_bar
    shape: polygon
    vertices: [[-0.07, -0.0125], [0.07, -0.0125], [0.07, 0.0125], [-0.07, 0.0125]]
    height: 0.03
    mass: 0.25
    friction: 0.5
    pcom: random
    symmetry: 2
  - name: z_block
    shape: polygon
    vertices: [[-0.015, -0.04], [0.05, -0.04], [0.05, -0.015], [0.015, -0.015], [0.015, 0.04],
               [-0.05, 0.04], [-0.05, 0.015], [-0.015, 0.015]]
    height: 0.04
    mass: 0.35
    friction: 0.45
    pcom: random
    symmetry: 2
  - name: kite
    shape: polygon
    vertices: [[0.0, -0.07], [0.035, 0.0], [0.0, 0.03], [-0.035, 0.0]]
    height: 0.035
    mass: 0.25
    friction: 0.5
    pcom: random
  - name: chevron
    shape: polygon
    vertices: [[-0.06, -0.01], [0.0, 0.03], [0.06, -0.01], [0.06, 0.02], [0.0, 0.06],
               [-0.06, 0.02]]
    height: 0.03
    mass: 0.25
    friction: 0.55
    pcom: random
  - name: house
    shape: polygon
    vertices: [[-0.04, -0.035], [0.04, -0.035], [0.04, 0.015], [0.0, 0.05], [-0.04, 0.015]]
    height: 0.045
    mass: 0.45
    friction: 0.45
    pcom: random
  - name: trapezoid_9_8          # near-symmetric: its 180-deg twin overlaps by ~0.91
    shape: polygon
    vertices: [[-0.045, -0.025], [0.045, -0.025], [0.04, 0.025], [-0.04, 0.025]]
    height: 0.04
    mass: 0.35
    friction: 0.5
    pcom: random
  - name: notched_bar            # near-symmetric: a 2 x 1 cm notch on one long side
    shape: polygon
    vertices: [[-0.05, -0.025], [0.05, -0.025], [0.05, 0.025], [0.01, 0.025], [0.01, 0.015],
               [-0.01, 0.015], [-0.01, 0.025], [-0.05, 0.025]]
    height: 0.035
    mass: 0.3
    friction: 0.45
    pcom: random
  - name: c_shape
    shape: polygon
    vertices: [[-0.04, -0.045], [0.04, -0.045], [0.04, -0.02], [-0.015, -0.02], [-0.015, 0.02],
               [0.04, 0.02], [0.04, 0.045], [-0.04, 0.045]]
    height: 0.04
    mass: 0.4
    friction: 0.5
    pcom: random
  - name: half_ellipse
    shape: polygon
    vertices: [[0.065, 0.0], [0.0563, 0.02], [0.0325, 0.0346], [0.0, 0.04], [-0.0325, 0.0346],
               [-0.0563, 0.02], [-0.065, 0.0]]
    height: 0.04
    mass: 0.45
    friction: 0.4
    pcom: random
