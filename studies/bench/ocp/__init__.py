"""Benchmarks of the OCPs: the groups of ``spraybench bench`` and the faster OCPs (issue 17)."""
