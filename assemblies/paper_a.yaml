# Configuration a of section IV of the paper: parallel joint axes (planar arm in a vertical plane).
# The same modules as paper_b.yaml, connected differently: link l1 mates
# joint j1 through its proximal_side connector. q is measured as in the paper,
# gravity is 9.8 m/s^2.
name: paper_a
description: "Paper configuration a: parallel joint axes (planar arm in a vertical plane)"
gravity: [0.0, 0.0, -9.8]
base:
  xyz: [0.0, 0.0, 0.0]
  rpy_deg: [-90.0, 0.0, 0.0]   # first joint axis horizontal
chain:
  - name: j1
    module: paper_joint
    mount: {connector: input, twist_deg: 0}
  - name: l1
    module: paper_link
    mate: {to: j1.output, connector: proximal_side, twist_deg: 270}
  - name: j2
    module: paper_joint
    mate: {to: l1.distal_side, connector: input, twist_deg: 0}
  - name: l2
    module: paper_link
    mate: {to: j2.output, connector: proximal_side, twist_deg: 180}
