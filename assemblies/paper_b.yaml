# Configuration b of section IV of the paper: perpendicular joint axes.
# The same modules as paper_a.yaml, connected differently: link l1 mates
# joint j1 through its proximal_axial connector. q is measured as in the paper,
# gravity is 9.8 m/s^2.
name: paper_b
description: "Paper configuration b: perpendicular joint axes"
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
    mate: {to: j1.output, connector: proximal_axial, twist_deg: 90}
  - name: j2
    module: paper_joint
    mate: {to: l1.distal_side, connector: input, twist_deg: 0}
  - name: l2
    module: paper_link
    mate: {to: j2.output, connector: proximal_side, twist_deg: 180}
