"""Independent checks of the robot model: the Lagrangian derivation and operation counts."""
