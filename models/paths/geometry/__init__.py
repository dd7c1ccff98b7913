"""Path geometry: space curves and frames, paint paths, polylines, the seed's curves, rasters."""
