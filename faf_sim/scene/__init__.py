"""Scene composition: asset resolution, props, placement."""
