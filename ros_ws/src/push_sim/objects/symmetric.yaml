# Three rotationally symmetric evaluation objects, reported in their own table and scored modulo
# their symmetry (push_planner.evaluation.metrics). Sizes, heights and masses like novel.yaml.
objects:
  - name: long_box
    shape: polygon
    vertices: [[-0.06, -0.02], [0.06, -0.02], [0.06, 0.02], [-0.06, 0.02]]
    height: 0.04
    mass: 0.35
    friction: 0.5
    pcom: random
    symmetry: 2
  - name: square
    shape: polygon
    vertices: [[-0.035, -0.035], [0.035, -0.035], [0.035, 0.035], [-0.035, 0.035]]
    height: 0.045
    mass: 0.4
    friction: 0.45
    pcom: random
    symmetry: 4
  - name: disc
    shape: circle
    radius: 0.04
    height: 0.035
    mass: 0.3
    friction: 0.5
    pcom: random
    symmetry: continuous
