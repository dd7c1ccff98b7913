"""Commands on the robot and its paths: ``summary``, ``fk``, ``ik``, ``urdf``, ``path``, ``teach``."""
