"""Path studies: arc lengths, singularity margins, teach-in deviations."""
