"""Pedestrian labels per frame of the training worlds (v5 layout) under a pedestrian count and street share.

KITTI's object labels (docs/streets.md, "The street layout"): 0.60 pedestrians per frame, 23.8 % of frames hold any.
Usage: python results/streets/pedestrians/calibrate.py FRAMES PROB LO HI   (prints one line per world and pooled)
"""

import sys
from dataclasses import replace

import numpy as np
import torch

sys.path.insert(0, "benchmarks")
from streets import preset_generator  # noqa: E402

from lc_active.data.synthetic import generate_frame  # noqa: E402

torch.set_num_threads(1)
frames, prob, lo, hi = int(sys.argv[1]), float(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
pooled = []
for seed, world in ((0, "avenue"), (3, "oldtown"), (4, "suburb"), (5, "arterial")):
    cfg = replace(preset_generator("vkitti", world), pedestrian_prob=prob, pedestrians=(lo, hi))
    counts = np.array([sum(lab["label"] == "Pedestrian" for lab in generate_frame(cfg, seed, i).labels) for i in range(frames)])
    pooled.append(counts)
    print(f"{world:9s} {frames} frames: {counts.mean():.2f} per frame, {100 * (counts > 0).mean():.1f} % with any")
c = np.concatenate(pooled)
print(f"pooled    pedestrian_prob={prob} pedestrians=[{lo}, {hi}]: {c.mean():.2f} per frame, {100 * (c > 0).mean():.1f} % with any"
      " (KITTI 0.60, 23.8 %)")
