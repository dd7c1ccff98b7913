"""Robot and path commands: ``summary``, ``fk``, ``ik``, ``urdf``, ``path``, ``teach``."""
