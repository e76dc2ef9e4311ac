# A 3-DOF spatial arm: base yaw, shoulder and elbow pitch, gripper. Upright at q = 0.
name: arm3_spatial
description: "3-DOF spatial arm (yaw, pitch, pitch) with a gripper"
gravity: [0.0, 0.0, -9.81]
base: {xyz: [0.0, 0.0, 0.0], rpy_deg: [0.0, 0.0, 0.0]}
chain:
  - {name: j1, module: joint_m, mount: {connector: input, twist_deg: 0}}
  - {name: c1, module: link_m_200, mate: {to: j1.output, connector: proximal_axial, twist_deg: 0}}
  - {name: j2, module: joint_m, mate: {to: c1.distal_side, connector: input, twist_deg: 0}}
  - {name: l2, module: link_m_400, mate: {to: j2.output, connector: proximal_side, twist_deg: 180}}
  - {name: j3, module: joint_m, mate: {to: l2.distal_side, connector: input, twist_deg: 0}}
  - {name: l3, module: link_m_400, mate: {to: j3.output, connector: proximal_side, twist_deg: 180}}
  - {name: g, module: gripper, mate: {to: l3.distal_axial, connector: input, twist_deg: 0}}
