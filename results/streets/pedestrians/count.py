"""Pedestrian and car labels per frame of each world of a generated data folder, and the training worlds pooled.

KITTI's object labels (docs/streets.md, "The street layout"): 0.60 pedestrians and 3.84 cars per frame, 23.8 % of
frames hold a pedestrian. Usage: python results/streets/pedestrians/count.py data/synthetic_v6/vkitti [...]
"""

import sys
from collections import Counter
from pathlib import Path

TRAINING = ("avenue", "oldtown", "suburb", "arterial")
for root in map(Path, sys.argv[1:]):
    print(f"{root}\n| world | frames | pedestrians per frame | frames with a pedestrian | cars per frame |\n|---|---|---|---|---|")
    pooled = Counter()
    for world in (*TRAINING, "test", "unseen"):
        mot = root / "vkitti_1.3.1_motgt" / f"{world}_clone.txt"
        if not mot.is_file():
            continue
        rows = [line.split() for line in mot.read_text().splitlines()[1:]]
        frames = len(list((root / "vkitti_1.3.1_depthgt" / world / "clone").glob("*.png")))
        peds = Counter(r[0] for r in rows if r[2] == "Pedestrian")
        cars = sum(r[2] == "Car" for r in rows)
        print(f"| {world} | {frames} | {sum(peds.values()) / frames:.2f} | {100 * len(peds) / frames:.1f} % | {cars / frames:.2f} |")
        if world in TRAINING:
            pooled += Counter(frames=frames, peds=sum(peds.values()), any=len(peds), cars=cars)
    f = pooled["frames"]
    print(f"| **training pooled** | {f} | {pooled['peds'] / f:.2f} | {100 * pooled['any'] / f:.1f} % | {pooled['cars'] / f:.2f} |")
    print("| KITTI (object labels) | 7,481 | 0.60 | 23.8 % | 3.84 |\n")
