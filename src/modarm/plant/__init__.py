"""Robot and plant (third step): rigid-body dynamics of eq. (1) from Pinocchio, joint
limits, URDF joint types, MuJoCo as a second physics engine."""
