"""Where do curtains land? Per planner: returns per curtain, the share on GT cars, and the cars they reach.

    python benchmarks/curtain_diagnostics.py --ckpt results/runs/dp3_s0/checkpoints/last.ckpt [--frames 30]

For the first test frames of the default synthetic data, runs the loop with the checkpoint's detector for
3 curtains with each planner and prints: curtain returns per curtain, the fraction of returns inside a GT
car box (grown by 0.3 m), the fraction of GT cars (within the detector range) with at least one single-beam
point, and with at least one curtain return. Used by the reproduction report's investigation.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from conftest import compose_config  # noqa: E402

from lc_active.data.scene import collate_scenes  # noqa: E402
from lc_active.train import build, make_planner  # noqa: E402

PLANNERS = ("dp", "fixed_15", "random", "frontoparallel_uncertainty", "greedy_minvel")


def points_in_boxes(points: torch.Tensor, boxes: torch.Tensor, margin: float = 0.3) -> torch.Tensor:
    """(P, 3) ego points, (M, 7) ego boxes -> (P, M) bool, inside each box grown by ``margin`` metres."""
    rel = points[:, None, :3] - boxes[None, :, :3]
    c, s = torch.cos(boxes[:, 6]), torch.sin(boxes[:, 6])
    local_x = rel[..., 0] * c + rel[..., 1] * s
    local_y = -rel[..., 0] * s + rel[..., 1] * c
    half = boxes[:, 3:6] / 2 + margin
    return (local_x.abs() <= half[:, 0]) & (local_y.abs() <= half[:, 1]) & (rel[..., 2].abs() <= half[:, 2])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--ckpt", type=Path, required=True)
    parser.add_argument("--frames", type=int, default=30)
    args = parser.parse_args()
    torch.set_num_threads(1)
    cfg = compose_config(["+experiment=synthetic_3curtains"], Path("/tmp/curtain_diagnostics"))
    datamodule, module, _ = build(cfg)
    datamodule.setup("test")
    module.load_state_dict(torch.load(args.ckpt, map_location="cpu", weights_only=False)["state_dict"])
    dataset = datamodule.scenes.dataset("test")
    loop = datamodule.loop
    lo, hi = torch.tensor(cfg.model.point_cloud_range[:3]), torch.tensor(cfg.model.point_cloud_range[3:])
    print(f"{args.frames} test frames, 3 curtains, detector {args.ckpt}")
    print(f"{'planner':<28}{'returns/curtain':>16}{'on GT cars':>12}{'cars w/ LiDAR pt':>18}{'cars w/ curtain pt':>20}")
    for name in PLANNERS:
        planner = make_planner(compose_config([f"planner={name}"], Path("/tmp/curtain_diagnostics")).planner, loop.device_model)
        n_ret = n_on = cars = cars_lidar = cars_curtain = 0
        gen = torch.Generator().manual_seed(0)
        for start in range(0, args.frames, 4):
            scenes = collate_scenes([dataset[i] for i in range(start, min(start + 4, args.frames))])
            steps = loop.run(module.detector, scenes.depth, scenes.camera, 3, detect_every_step=False, planner=planner, generator=gen)
            points = steps[-1].points
            for b in range(len(scenes)):
                car = torch.tensor([n == "Car" for n in scenes.names[b]], dtype=torch.bool)
                boxes = scenes.boxes[b][car]
                boxes = boxes[((boxes[:, :3] >= lo) & (boxes[:, :3] <= hi)).all(1)]
                pts = points[points[:, 0] == b]
                is_lidar = pts[:, 4] == 1.0
                inside = points_in_boxes(pts[:, 1:4], boxes) if len(boxes) else torch.zeros(len(pts), 0, dtype=torch.bool)
                n_ret += int((~is_lidar).sum())
                n_on += int(inside[~is_lidar].any(1).sum()) if len(boxes) else 0
                cars += len(boxes)
                cars_lidar += int(inside[is_lidar].any(0).sum())
                cars_curtain += int(inside[~is_lidar].any(0).sum())
        curtains = 3 * args.frames
        print(f"{name:<28}{n_ret / curtains:>16.0f}{n_on / max(n_ret, 1):>12.1%}{cars_lidar / max(cars, 1):>18.1%}{cars_curtain / max(cars, 1):>20.1%}")


if __name__ == "__main__":
    main()
