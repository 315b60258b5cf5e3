"""Measure p0 of the visibility-aware utility: the rate of positive anchors in the camera's field of view.

    python benchmarks/prior_occupancy.py [--frames 200] [--map results/prior_map.pt] [overrides ...]

For ``--frames`` training frames spread evenly over the training split of the configured data (every world;
default: the synthetic main job), assigns the detector's anchor targets exactly as training does and divides
the number of positive anchors by the number of anchors whose centre lies inside the camera's horizontal field
of view, up to the map's depth.
``--map PATH`` also writes the prior map ``p0(cell)`` on the planner's grid (camera xz; (nx, nz)): the share of
the frames in which the cell holds a positive anchor of any rotation (``prior_occupancy=PATH`` reads it).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import torch
from hydra.utils import instantiate

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import config_and_split  # noqa: E402

from lc_active.lit_module import training_targets  # noqa: E402
from lc_active.models.second.targets import assign_targets  # noqa: E402
from lc_active.uncertainty import anchor_map_to_camera_grid, binary_entropy_bits  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--frames", type=int, default=200)
    parser.add_argument("--map", type=Path, help="also write the prior map p0(cell) here (torch.save)")
    parser.add_argument("overrides", nargs="*", default=["+experiment=synthetic_3curtains"])
    args = parser.parse_args()
    torch.set_num_threads(1)
    cfg, dataset = config_and_split(args.overrides, "train", "/tmp/prior_occupancy")
    model = instantiate(cfg.model)
    anchors = model.anchors.reshape(-1, 7)
    camera = dataset[0].camera
    half_fov = torch.atan2(torch.tensor(camera.width / 2), torch.tensor(camera.fx))
    in_fov = (anchors[:, 0] > 0) & (torch.atan2(anchors[:, 1].abs(), anchors[:, 0]) <= half_fov)
    positives = anchors_seen = 0
    occupied = torch.zeros(model.anchors.shape[1:3])  # (NY, NX): frames with a positive anchor of any rotation there
    n = min(args.frames, len(dataset))
    for i in torch.linspace(0, len(dataset) - 1, n).round().long().tolist():
        scene = dataset[i]
        gt = training_targets([scene.boxes], [scene.names], ("Car",))
        labels = assign_targets(anchors, gt, **model.assign_cfg)["labels"][0]
        positives += int(((labels == 1) & in_fov).sum())
        occupied += (labels == 1).reshape(model.anchors.shape[:3]).any(0).float()
        anchors_seen += int(in_fov.sum())
    p0 = positives / anchors_seen
    print(f"{n} training frames, {int(in_fov.sum())} anchors in the camera FOV per frame, {positives / n:.1f} positive per frame")
    print(f"p0 = {p0:.5f}, H(p0) = {float(binary_entropy_bits(torch.tensor(p0))):.4f} bits")
    if args.map:
        prior, _ = anchor_map_to_camera_grid((occupied / n)[None], model.anchors)
        args.map.parent.mkdir(parents=True, exist_ok=True)
        torch.save({"prior": prior[0].clamp(max=1 - 1e-6), "frames": n, "overrides": list(args.overrides)}, args.map)
        print(f"prior map {tuple(prior.shape[1:])} written to {args.map}: max {float(prior.max()):.3f}, "
              f"{int((prior > 0).sum())} cells ever occupied")


if __name__ == "__main__":
    main()
