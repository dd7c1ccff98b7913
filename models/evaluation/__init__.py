"""Evaluating CasADi functions: NumPy batches and compiled C."""
