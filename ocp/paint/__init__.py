"""Painting OCPs (problem 2): the problem, its phases, the solve and its evaluation."""
