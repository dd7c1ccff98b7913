"""The parts to paint: the seed's plate and sampled surfaces."""
