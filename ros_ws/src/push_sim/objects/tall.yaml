# Tall, narrow objects for the planner's tipping check (planning/tipping.py): plates on edge, bars
# and notched bars 1-1.6 cm thick and 8-12 cm tall, on which a push across the thin side tips the
# object over in the simulator, and two upright blocks 2.5-3 cm thick and 7-9 cm tall that only
# pushes within about 20 deg of their long side leave standing. Never used for tuning the
# planner's other settings.
objects:
  - name: plate_on_edge
    shape: polygon
    vertices: [[-0.05, -0.005], [0.05, -0.005], [0.05, 0.005], [-0.05, 0.005]]
    height: 0.10
    mass: 0.2
    friction: 0.5
    pcom: random
    symmetry: 2
  - name: long_plate
    shape: polygon
    vertices: [[-0.06, -0.006], [0.06, -0.006], [0.06, 0.006], [-0.06, 0.006]]
    height: 0.12
    mass: 0.3
    friction: 0.5
    pcom: random
    symmetry: 2
  - name: tall_bar
    shape: polygon
    vertices: [[-0.04, -0.008], [0.04, -0.008], [0.04, 0.008], [-0.04, 0.008]]
    height: 0.12
    mass: 0.3
    friction: 0.55
    pcom: random
    symmetry: 2
  - name: notched_bar
    shape: polygon
    vertices: [[-0.05, -0.008], [0.05, -0.008], [0.05, 0.008], [0.01, 0.008], [0.01, 0.0],
               [-0.01, 0.0], [-0.01, 0.008], [-0.05, 0.008]]
    height: 0.10
    mass: 0.25
    friction: 0.5
    pcom: random
  - name: upright_block
    shape: polygon
    vertices: [[-0.04, -0.015], [0.04, -0.015], [0.04, 0.015], [-0.04, 0.015]]
    height: 0.09
    mass: 0.3
    friction: 0.5
    pcom: random
    symmetry: 2
  - name: upright_plank
    shape: polygon
    vertices: [[-0.05, -0.0125], [0.05, -0.0125], [0.05, 0.0125], [-0.05, 0.0125]]
    height: 0.07
    mass: 0.25
    friction: 0.5
    pcom: random
    symmetry: 2
