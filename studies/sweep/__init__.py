"""Sweeps on Dask: the spec, the seeded samples, the per-task result store, the batched runs."""
