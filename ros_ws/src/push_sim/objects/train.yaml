# Nine training objects (docs/INTERFACES.md object YAML). Sizes 6-14 cm, heights 3-5 cm, masses 0.2-0.6 kg.
# The PCOM is drawn at random per episode (push_sim.objects.sample_pcom).
objects:
  - name: box_long
    shape: polygon
    vertices: [[-0.06, -0.025], [0.06, -0.025], [0.06, 0.025], [-0.06, 0.025]]
    height: 0.04
    mass: 0.4
    friction: 0.5
    pcom: random
    symmetry: 2
  - name: box_square
    shape: polygon
    vertices: [[-0.04, -0.04], [0.04, -0.04], [0.04, 0.04], [-0.04, 0.04]]
    height: 0.05
    mass: 0.5
    friction: 0.45
    pcom: random
    symmetry: 4
  - name: triangle
    shape: polygon
    vertices: [[-0.05, -0.035], [0.05, -0.035], [-0.05, 0.035]]
    height: 0.03
    mass: 0.25
    friction: 0.5
    pcom: random
  - name: l_block
    shape: polygon
    vertices: [[0.0, 0.0], [0.08, 0.0], [0.08, 0.03], [0.03, 0.03], [0.03, 0.07], [0.0, 0.07]]
    height: 0.04
    mass: 0.3
    friction: 0.5
    pcom: random
  - name: t_block
    shape: polygon
    vertices: [[-0.015, -0.05], [0.015, -0.05], [0.015, 0.02], [0.05, 0.02], [0.05, 0.05],
               [-0.05, 0.05], [-0.05, 0.02], [-0.015, 0.02]]
    height: 0.035
    mass: 0.35
    friction: 0.55
    pcom: random
  - name: cross
    shape: polygon
    vertices: [[-0.0175, -0.05], [0.0175, -0.05], [0.0175, -0.0175], [0.05, -0.0175],
               [0.05, 0.0175], [0.0175, 0.0175], [0.0175, 0.05], [-0.0175, 0.05],
               [-0.0175, 0.0175], [-0.05, 0.0175], [-0.05, -0.0175], [-0.0175, -0.0175]]
    height: 0.04
    mass: 0.4
    friction: 0.5
    pcom: random
    symmetry: 4
  - name: ellipse
    shape: polygon
    vertices: [[0.0600, 0.0000], [0.0554, 0.0134], [0.0424, 0.0247], [0.0230, 0.0323],
               [0.0000, 0.0350], [-0.0230, 0.0323], [-0.0424, 0.0247], [-0.0554, 0.0134],
               [-0.0600, 0.0000], [-0.0554, -0.0134], [-0.0424, -0.0247], [-0.0230, -0.0323],
               [0.0000, -0.0350], [0.0230, -0.0323], [0.0424, -0.0247], [0.0554, -0.0134]]
    height: 0.03
    mass: 0.3
    friction: 0.4
    pcom: random
    symmetry: 2
  - name: disk
    shape: circle
    radius: 0.04
    height: 0.03
    mass: 0.2
    friction: 0.4
    pcom: random
    symmetry: continuous
  - name: trapezoid
    shape: polygon
    vertices: [[-0.055, -0.03], [0.055, -0.03], [0.03, 0.03], [-0.03, 0.03]]
    height: 0.045
    mass: 0.45
    friction: 0.5
    pcom: random
