# A 6-DOF anthropomorphic arm: heavy actuators at base yaw and shoulder, a reducer to the
# medium flange, elbow pitch, then a roll-pitch-roll wrist built with two elbow links.
name: arm6_anthropomorphic
description: "6-DOF anthropomorphic arm (yaw, pitch, pitch, roll, pitch, roll)"
gravity: [0.0, 0.0, -9.81]
base: {xyz: [0.0, 0.0, 0.0], rpy_deg: [0.0, 0.0, 0.0]}
chain:
  - {name: j1, module: joint_l, mount: {connector: input, twist_deg: 0}}
  - {name: c1, module: link_l_200, mate: {to: j1.output, connector: proximal_axial, twist_deg: 0}}
  - {name: j2, module: joint_l, mate: {to: c1.distal_side, connector: input, twist_deg: 0}}
  - {name: l2, module: link_l_400, mate: {to: j2.output, connector: proximal_side, twist_deg: 180}}
  - {name: a2, module: adapter_l_m, mate: {to: l2.distal_side, connector: input, twist_deg: 0}}
  - {name: j3, module: joint_m, mate: {to: a2.output, connector: input, twist_deg: 0}}
  - {name: l3, module: link_m_400, mate: {to: j3.output, connector: proximal_side, twist_deg: 180}}
  - {name: j4, module: joint_m, mate: {to: l3.distal_axial, connector: input, twist_deg: 0}}
  - {name: e4, module: elbow_m, mate: {to: j4.output, connector: input, twist_deg: 0}}
  - {name: j5, module: joint_m, mate: {to: e4.output, connector: input, twist_deg: 0}}
  - {name: e5, module: elbow_m, mate: {to: j5.output, connector: input, twist_deg: 180}}
  - {name: j6, module: joint_m, mate: {to: e5.output, connector: input, twist_deg: 0}}
  - {name: g, module: gripper, mate: {to: j6.output, connector: input, twist_deg: 0}}
