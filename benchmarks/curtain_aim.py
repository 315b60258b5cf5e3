"""Does the first curtain land on the cars' visible surfaces? Per planner, per GT car in range: whether the curtain
crosses the car's bird's-eye footprint, whether it returns from the car, and how far behind the visible surface it lies.

    python benchmarks/curtain_aim.py --ckpt results/streets/runs/schedule_vkitti/checkpoints/last.ckpt --frames 200 \
        [OVERRIDE ...] --planners dp oracle

(Hydra overrides, e.g. ``utility=probability``, go before ``--planners``, which takes every word after it.)

A curtain returns from a surface only inside its return band (planar depth within a few centimetres at 10 m, 0.26 m
at 20 m, 0.58 m at 30 m for the original's hit rule), and a camera ray through a car sees the car's near surface:
a curtain that crosses the car's footprint on that ray, but behind the surface, returns nothing from it. The
detector's scores, and so the entropy map, live at anchor centres, which lie between half a car's width and half
its length behind the surface it shows. For the first curtain of each frame (planned on the first look) this
prints, per planner: the share of the cars in range (class Car, inside the detector's range) whose footprint the
curtain crosses on at least one ray, the share that returns at least one point from them (a fused return in the
box grown by 0.3 m, as ``curtain_diagnostics.py``), the share of the crossed cars that return, and for the cars
crossed without a return the offset of the curtain behind the car's visible surface (planar depth, metres; on each
such car the crossing ray of smallest offset; median and quartiles). The visible surface of column t is the
nearest depth-map pixel of that column inside the car's box (grown by 0.1 m, the oracle's margin) within the
curtain's vertical extent.

Then, for the first look's map itself (the one every planner here is given; the DP's node utilities on it): on the
rays whose nodes pass through a car's footprint, the share where the car's nodes hold the ray's largest utility
(the DP, which takes one node per ray, goes there unless the galvo's limits forbid it), and the mean of that largest
utility inside the car and elsewhere on those rays, over the cars the single beam saw (a point in the box grown by
0.3 m) and those it missed.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import torch

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import add_trained_loop_arguments, compose_config, trained_loop  # noqa: E402

from lc_active.data.scene import collate_scenes  # noqa: E402
from lc_active.geometry.boxes import points_in_boxes  # noqa: E402
from lc_active.planning.factory import make_planner  # noqa: E402
from lc_active.planning.oracle import surface_pixels  # noqa: E402


def in_footprint(xy: torch.Tensor, boxes: torch.Tensor) -> torch.Tensor:
    """(T, M) bool: ego bird's-eye points ``xy`` (T, 2) inside the footprints of ego boxes (M, 7); NaN points are outside."""
    d = xy.unsqueeze(1) - boxes[:, :2].unsqueeze(0)  # (T, M, 2)
    c, s = boxes[:, 6].cos(), boxes[:, 6].sin()
    along, across = d[..., 0] * c + d[..., 1] * s, -d[..., 0] * s + d[..., 1] * c
    return (along.abs() <= boxes[:, 3] / 2) & (across.abs() <= boxes[:, 4] / 2)


def visible_surface_depth(depth: torch.Tensor, camera, simulator, boxes: torch.Tensor, margin_m: float = 0.1) -> torch.Tensor:
    """(W, M) planar depth (m) of the nearest pixel of each column inside each ego box (grown by ``margin_m``) within
    the curtain's vertical extent at that pixel's depth (the oracle's surface pixels); +inf where the column shows none
    of the box. ``depth`` (H, W)."""
    _, u, owner, d = surface_pixels(depth.unsqueeze(0), camera, simulator, [boxes.double()], margin_m)
    m = max(boxes.shape[0], 1)
    out = torch.full((depth.shape[1] * m,), float("inf"), dtype=torch.float64, device=d.device)
    out.scatter_reduce_(0, u * m + owner, d, reduce="amin")
    return out.view(depth.shape[1], m)[:, : boxes.shape[0]]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_trained_loop_arguments(parser, frames=60)
    parser.add_argument("--planners", nargs="+", default=["dp", "oracle"], help="planner configs to compare")
    args = parser.parse_args()
    torch.set_num_threads(1)
    cfg, datamodule, detector = trained_loop([f"+experiment={args.experiment}", *args.overrides], args.ckpt, "/tmp/curtain_aim")
    dataset, loop = datamodule.scenes.dataset("test"), datamodule.loop
    lo, hi = torch.tensor(cfg.model.point_cloud_range[:3]), torch.tensor(cfg.model.point_cloud_range[3:])
    print(f"{args.frames} test frames, the first curtain, detector {args.ckpt}, loop of +experiment={args.experiment}")
    print(f"{'planner':<16}{'cars':>6}{'crossed':>9}{'returned':>10}{'crossed: returned':>19}"
          f"{'offset behind surface, crossed w/o return (m): p25 / median / p75':>68}")
    dp = make_planner(compose_config(["planner=dp"], Path("/tmp/curtain_aim")).planner, loop.device_model)
    nodes = dp.graph().nodes  # (T, N, 2) camera x, z
    peaks = {"seen": [], "missed": []}  # per car: (share of its rays it peaks on, mean max inside, mean max elsewhere)
    for index, name in enumerate(args.planners):
        planner = make_planner(compose_config([f"planner={name}"], Path("/tmp/curtain_aim")).planner, loop.device_model)
        gen = torch.Generator().manual_seed(0)
        cars = crossed = returned = crossed_returned = 0
        offsets = []
        for start in range(0, args.frames, 4):
            scenes = collate_scenes([dataset[i] for i in range(start, min(start + 4, args.frames))])
            steps = loop.run(detector, scenes.depth, scenes.camera, 1, planner=planner, generator=gen, scenes=scenes)
            first, last = steps[0].points, steps[-1].points
            for b in range(len(scenes)):
                car = torch.tensor([n == "Car" for n in scenes.names[b]], dtype=torch.bool).reshape(-1)
                car &= ((scenes.boxes[b][:, :3] >= lo) & (scenes.boxes[b][:, :3] <= hi)).all(1)
                boxes = scenes.boxes[b][car].double()
                if not boxes.shape[0]:
                    continue
                profile = steps[0].profile[b].double()  # (T, 2) camera x, z
                cross = in_footprint(torch.stack((profile[:, 1], -profile[:, 0]), 1), boxes)  # (T, M)
                lidar, fused = first[first[:, 0] == b, 1:4], last[last[:, 0] == b, 1:4]
                in_lidar = points_in_boxes(lidar, boxes, 0.3).sum(0)  # (M,) first-look points per car (box grown by 0.3 m)
                got = points_in_boxes(fused, boxes, 0.3).sum(0) > in_lidar
                surface = visible_surface_depth(scenes.depth[b], scenes.camera, loop.simulator, boxes)  # (T, M)
                behind = torch.where(cross & torch.isfinite(surface), profile[:, 1:2] - surface, float("inf")).amin(0)
                if index == 0:  # the first look's map is the same for every planner
                    u = dp.utilities(steps[0].utility[b : b + 1], steps[0].grid)[0].double()  # (T, N), -inf outside the FOV
                    inside = in_footprint(torch.stack((nodes[..., 1], -nodes[..., 0]), -1).reshape(-1, 2), boxes)
                    inside = inside.view(*u.shape, -1) & torch.isfinite(u).unsqueeze(-1)  # (T, N, M)
                    seen = in_lidar > 0
                    for m in range(boxes.shape[0]):
                        rays = inside[..., m].any(1)
                        if not bool(rays.any()):
                            continue
                        mask = inside[rays, :, m]
                        car_max = torch.where(mask, u[rays], -torch.inf).amax(1)
                        rest_max = torch.where(~mask & torch.isfinite(u[rays]), u[rays], -torch.inf).amax(1).clamp(min=0)
                        peaks["seen" if bool(seen[m]) else "missed"].append(
                            ((car_max >= rest_max).double().mean().item(), car_max.mean().item(), rest_max.mean().item()))
                hit = cross.any(0)
                cars += boxes.shape[0]
                crossed += int(hit.sum())
                returned += int(got.sum())
                crossed_returned += int((hit & got).sum())
                offsets.append(behind[hit & ~got & torch.isfinite(behind)])
        off = torch.cat(offsets) if offsets else torch.zeros(0, dtype=torch.float64)
        q = off.quantile(torch.tensor([0.25, 0.5, 0.75], dtype=torch.float64)).tolist() if off.numel() else [float("nan")] * 3
        print(f"{name:<16}{cars:>6}{crossed / max(cars, 1):>9.1%}{returned / max(cars, 1):>10.1%}"
              f"{crossed_returned / max(crossed, 1):>19.1%}{f'{q[0]:.2f} / {q[1]:.2f} / {q[2]:.2f} ({off.numel()} cars)':>68}")
    print(f"\nthe first look's map ({loop.utility}), on the rays through each car's footprint: the share where the car holds the "
          "ray's largest node utility, and the mean largest utility inside the car / elsewhere on those rays")
    for subset, rows in peaks.items():
        share, car_max, rest_max = (sum(col) / max(len(rows), 1) for col in zip(*rows)) if rows else (float("nan"),) * 3
        print(f"{subset:<8}{len(rows):>6} cars  peaks on {share:6.1%} of their rays  largest utility {car_max:.3f} inside / {rest_max:.3f} elsewhere")


if __name__ == "__main__":
    main()
