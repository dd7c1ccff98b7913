"""Benchmarks of the robot model: dynamics, URDF arms, IK, the exported controller."""
