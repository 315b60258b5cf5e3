"""Pure geometry: frames, the pinhole camera, box conversions and rotated-box overlaps (no torch.nn)."""
