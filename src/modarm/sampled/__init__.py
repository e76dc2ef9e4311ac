"""The paper's law on a sampled drive: the linearised loop, the local inertia bound and the
per-joint design (docs/sampled_design.md).

* :mod:`modarm.sampled.local_loop`: the drive's timing, the loop's transition matrix, the
  closed-form bound and the numerical budget;
* :mod:`modarm.sampled.inertia`: the inertia bound each joint knows from its own module data;
* :mod:`modarm.sampled.design`: the design's parameters per joint (pure functions of local
  data, T_s and the delay) and its named elements;
* :mod:`modarm.sampled.drives`: drive data with sources (reflected rotor inertia, timing);
* :mod:`modarm.sampled.controller`: ``fuzzy_sampled``, the paper's law with the design, a
  plugin controller (entry point of group ``modarm.controllers``);
* :mod:`modarm.sampled.deploy`: the deployment table from the store of the suite
  ``benchmarks/deploy-v1.yaml`` (``modarm study deploy``);
* :mod:`modarm.sampled.guarantees`: eq. (44) term by term and eq. (43) on the suite's runs.
"""
