"""The report: running every study, the index and the seed-vs-ours table."""
