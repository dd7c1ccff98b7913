"""Robot OCPs: the terminal transfer (problem 1), NMPC (problem 3), dynamics forms."""
