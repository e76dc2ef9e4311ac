# The paper's controller on real drives: every shipped assembly and the fixed-base
# example-robot-data arms under three drives, each closing its loop at 1 kHz with the
# one-period computation delay; the paper's parameters beside the sampled-data design
# (fuzzy_sampled, docs/sampled_design.md), PD and computed torque (exact and on a model whose
# masses are 20 % high), and the design's own continuous-time run (the numbers designed for
# the drive, run on the ideal profile).
#
# Regenerate the table of README.md ("The paper's law on real drives") with:
#   modarm study deploy
# (= modarm benchmark benchmarks/deploy-v1.yaml, then the deployment table from its store,
# results/deploy-v1.sqlite; run it again to resume after a kill).
suite: deploy-v1
description: >
  The paper's law (fuzzy, the paper's parameters) and its sampled-data design (design:
  fuzzy_sampled for the drive it runs on) under the module, hebi and industrial drives at
  T_s = 1 ms with the one-period delay, beside PD, computed torque and computed torque on a
  +20 % mass model (fair gains); design_ideal[DRIVE] is the design for DRIVE run in continuous time
  (profile ideal), the reference of the bar "within 3x its own continuous-time error".
duration: 10
settle: 5
assemblies: ["*", "example:*"]
controllers:
  - {name: fuzzy, controller: fuzzy, profiles: [module, hebi, industrial]}
  - {name: design, controller: fuzzy_sampled, profiles: [module, hebi, industrial]}
  - {name: pd, controller: pd, gains: fair, profiles: [module, hebi, industrial]}
  - {name: ct, controller: ct, gains: fair, profiles: [module, hebi, industrial]}
  - name: ct_mass+20%
    controller: ct
    gains: fair
    params: {mass_scale: 1.2}
    profiles: [module, hebi, industrial]
  - name: design_ideal[module]
    controller: fuzzy_sampled
    params: {profile: module, period: 1.0e-3, delay: 1}
    profiles: [ideal]
  - name: design_ideal[hebi]
    controller: fuzzy_sampled
    params: {profile: hebi}
    profiles: [ideal]
  - name: design_ideal[industrial]
    controller: fuzzy_sampled
    params: {profile: industrial, period: 1.0e-3}
    profiles: [ideal]
profiles:
  - {name: module, profile: module, control_period: 1.0e-3, computation_delay: true}
  - hebi
  - {name: industrial, profile: industrial, control_period: 1.0e-3}
  - ideal
tasks: [default]
rank: max_abs_e
