"""spraybench studies: composed experiments, the CLI, benchmarks and the report."""
