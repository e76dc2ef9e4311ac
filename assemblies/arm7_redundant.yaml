# A 7-DOF redundant arm, yaw-pitch-roll shoulder, pitch elbow, roll-pitch-roll wrist
# (axes z, x, z, x, z, x, z at q = 0). Heavy actuators up to the upper-arm roll.
name: arm7_redundant
description: "7-DOF redundant arm (yaw, pitch, roll, pitch, roll, pitch, roll)"
gravity: [0.0, 0.0, -9.81]
base: {xyz: [0.0, 0.0, 0.0], rpy_deg: [0.0, 0.0, 0.0]}
chain:
  - {name: j1, module: joint_l, mount: {connector: input, twist_deg: 0}}
  - {name: c1, module: link_l_200, mate: {to: j1.output, connector: proximal_axial, twist_deg: 0}}
  - {name: j2, module: joint_l, mate: {to: c1.distal_side, connector: input, twist_deg: 0}}
  - {name: e2, module: elbow_l, mate: {to: j2.output, connector: input, twist_deg: 180}}
  - {name: j3, module: joint_l, mate: {to: e2.output, connector: input, twist_deg: 0}}
  - {name: l3, module: link_l_400, mate: {to: j3.output, connector: proximal_axial, twist_deg: 180}}
  - {name: a3, module: adapter_l_m, mate: {to: l3.distal_side, connector: input, twist_deg: 0}}
  - {name: j4, module: joint_m, mate: {to: a3.output, connector: input, twist_deg: 0}}
  - {name: l4, module: link_m_400, mate: {to: j4.output, connector: proximal_side, twist_deg: 180}}
  - {name: j5, module: joint_m, mate: {to: l4.distal_axial, connector: input, twist_deg: 0}}
  - {name: e5, module: elbow_m, mate: {to: j5.output, connector: input, twist_deg: 0}}
  - {name: j6, module: joint_m, mate: {to: e5.output, connector: input, twist_deg: 0}}
  - {name: e6, module: elbow_m, mate: {to: j6.output, connector: input, twist_deg: 180}}
  - {name: j7, module: joint_m, mate: {to: e6.output, connector: input, twist_deg: 0}}
  - {name: g, module: gripper, mate: {to: j7.output, connector: input, twist_deg: 0}}
