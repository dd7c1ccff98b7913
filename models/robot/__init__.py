"""The robot: its file, kinematics, closed-form IK, dynamics, and their checks."""
