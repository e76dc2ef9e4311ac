"""Assembly (second step): an assembly file + the module library -> one URDF and its
Pinocchio models (:class:`modarm.assembly.robot.Robot`); example-robot-data arms; the
robot argument of the command line."""
