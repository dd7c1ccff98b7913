"""Painting paths: curves and frames, knots, joint splines, teach-in, scenarios."""
