"""Paint: the spray gun, surfaces, the gun's history, deposition and coating."""
