"""Studies built on runs of the simulation: each composes many runs and writes a report.

* :mod:`modarm.studies.reproduction`: Section IV of the paper, the error figures as a band
  over steps and membership variants (``modarm reproduce``);
* :mod:`modarm.studies.attenuation`: rho as an attenuation level, the measured L2 gain
  from w to e against rho (``modarm study attenuation``);
* :mod:`modarm.studies.robustness`: the same controllers under real drives and sensors
  (``modarm study robustness``): suites of the benchmark engine (:mod:`modarm.benchmark`),
  measured by its full-rate metrics, reported by :mod:`modarm.studies.robustness_report`.

Every run is composed as ``modarm simulate`` composes one
(:func:`modarm.sim.composition.compose_run`, or its run step
:func:`modarm.sim.experiments.run_case` at a fixed step).

The package sits above the simulation (:mod:`modarm.sim`), the H-infinity check
(:mod:`modarm.hinf`) and the benchmark engine on the data path: it imports them, they
never import it.
"""
