"""Robot-model studies: checks against Lagrange and Pinocchio, operation counts."""
