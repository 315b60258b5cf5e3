"""Where do curtains land? Per planner: returns per curtain, the share on GT cars, and the cars they reach.

    python benchmarks/curtain_diagnostics.py --ckpt results/runs/dp3_s0/checkpoints/last.ckpt [--frames 30] [OVERRIDE ...]
    python benchmarks/curtain_diagnostics.py --ckpt synthetic_3curtains --experiment synthetic_visibility --planners dp

For the first test frames of the synthetic data (``+experiment=synthetic_3curtains``, or ``--experiment``'s,
e.g. another utility, plus any Hydra overrides, e.g. another data root), runs the loop with the checkpoint's
detector for ``--curtains`` (default 3) curtains with each planner and prints: curtain returns per curtain, the fraction of returns inside a GT car box (grown by
0.3 m), the fraction of GT cars (within the detector range) with at least one single-beam point, with at
least one curtain return, and of the cars without single-beam points the fraction that a curtain reaches.
Then, per planner, 3D AP@0.5 (moderate, R11 and R40) after 0..K curtains on every car in range (``all``) and on two
disjoint sets of cars: those
the single beam saw (at least one of its points in the box grown by 0.3 m; every other car is ignored) and
those in range it missed (no such point; every other car is ignored). An ignored car is KITTI's neutral class
(``Van`` for ``Car``): a detection on it is neither a true nor a false positive. So a utility that reaches more
missed cars is judged on them, and on whether it loses on the cars the first look already had. The same AP is also
given on the cars nearer than ``--near-m`` (default 30 m, horizontal distance from the LiDAR) and on those at or
beyond it (``near`` / ``far``), to tell a world's distances from the detector's generalisation, and on the cars whose
heading lies within ``--aligned-deg`` (default 22.5, half way to the diagonal) of the ego's forward axis or its
reverse and on the others (``aligned`` / ``oblique``, ego frame), to tell a world's car headings from the rest.
With ``--oracle-cars seen`` (or ``missed``) a ground-truth planner (``oracle``, ``oracle_errors``) is shown only the
cars the single beam saw (or missed), the others renamed ``DontCare`` for it alone: which cars its gain comes from.
Used by the reproduction report's investigations and its visibility section.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import ALIGNED_DEG, add_trained_loop_arguments, aligned, compose_config, trained_loop  # noqa: E402

from lc_active.evaluation.kitti import kitti_records  # noqa: E402
from lc_active.data.scene import collate_scenes  # noqa: E402
from lc_active.evaluation.kitti import counted_gt, evaluate  # noqa: E402
from lc_active.geometry.boxes import points_in_boxes  # noqa: E402
from lc_active.planning.factory import make_planner  # noqa: E402

PLANNERS = ("oracle", "dp", "fixed_15", "random", "frontoparallel_uncertainty", "greedy_minvel")
SUBSETS = ("all", "seen", "missed", "near", "far", "aligned", "oblique")  # every car; with a single-beam point / in range
# without one; by distance; by heading
KEY = "3d/moderate/iou0.5"


def only(gt: dict[str, np.ndarray], keep: np.ndarray) -> dict[str, np.ndarray]:
    """``gt`` (a KITTI GT annotation) with the cars outside ``keep`` (G,) bool relabelled as the neutral class."""
    names = gt["name"].copy()
    names[(names == "Car") & ~keep] = "Van"
    return {**gt, "name": names}


def car_subsets(boxes: torch.Tensor, seen: torch.Tensor, near_m: float, aligned_deg: float) -> dict[str, torch.Tensor]:
    """``{subset: (M,) bool}`` for the ``SUBSETS`` of (M, 7) ego boxes ``(x, y, z, l, w, h, yaw)``: ``seen`` (M,) bool
    (a single-beam point in the box) and not; horizontal distance below ``near_m`` metres and not; heading within
    ``aligned_deg`` degrees of the forward axis or its reverse (|sin yaw| below sin of it) and not."""
    near = boxes[:, :2].norm(dim=1) < near_m
    along = aligned(boxes[:, 6], aligned_deg)
    return dict(zip(SUBSETS, (torch.ones_like(seen), seen, ~seen, near, ~near, along, ~along)))


def seen_by(points: torch.Tensor, scenes) -> list[torch.Tensor]:
    """Per sample, (M_b,) bool: whether the first look ``points`` (P, 5) ego put a point in each GT box (grown by
    0.3 m), the ``seen`` rule of every table here."""
    return [points_in_boxes(points[points[:, 0] == b, 1:4], scenes.boxes[b], 0.3).any(0) for b in range(len(scenes))]


def keep_cars(scenes, keep: list[torch.Tensor]):
    """``scenes`` with the cars outside ``keep`` (per sample (M_b,) bool) renamed ``DontCare``: what a ground-truth
    planner that should aim only at some cars is given (the evaluation keeps the true scenes)."""
    names = [[n if (n != "Car" or bool(k)) else "DontCare" for n, k in zip(ns, ks)] for ns, ks in zip(scenes.names, keep)]
    return replace(scenes, names=names)


def read_report(text: str) -> tuple[dict[str, float], dict[tuple[str, str], tuple[int, list[tuple[float, float]]]]]:
    """What :func:`main` printed, read back: ``(reached, ap)``, with ``reached[planner]`` the percentage of the
    cars in range without a single-beam point that a curtain reaches, and ``ap[(planner, subset)]`` the number
    of moderate cars and the ``(R11, R40)`` after 0..K curtains."""
    reached, ap = {}, {}
    for line in text.splitlines():
        words = line.split()
        if len(words) == 7 and words[-1].count("/") == 1 and words[2].endswith("%"):
            reached[words[0]] = float(words[5].rstrip("%"))
        elif len(words) > 3 and words[1] in SUBSETS and words[2].isdigit():
            values = " ".join(words[3:]).replace(" / ", "/").split()
            ap[(words[0], words[1])] = (int(words[2]), [tuple(float(v) for v in pair.split("/")) for pair in values])
    return reached, ap


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_trained_loop_arguments(parser, frames=30)
    parser.add_argument("--curtains", type=int, default=3, help="curtains per frame (K)")
    parser.add_argument("--planners", nargs="+", default=list(PLANNERS), help="planner configs to compare")
    parser.add_argument("--near-m", type=float, default=30.0, help="the distance that splits near from far cars (m)")
    parser.add_argument("--aligned-deg", type=float, default=ALIGNED_DEG,
                        help="cars whose heading is within this of the ego's forward axis or its reverse are aligned (deg)")
    parser.add_argument("--oracle-cars", choices=("all", "seen", "missed"), default="all",
                        help="the cars a ground-truth planner is shown: all, or only those the single beam saw / missed "
                             "(a diagnostic: which cars its gain comes from)")
    args = parser.parse_args()
    torch.set_num_threads(1)
    cfg, datamodule, detector = trained_loop([f"+experiment={args.experiment}", *args.overrides], args.ckpt,
                                             "/tmp/curtain_diagnostics")
    dataset = datamodule.scenes.dataset("test")
    loop = datamodule.loop
    lo, hi = torch.tensor(cfg.model.point_cloud_range[:3]), torch.tensor(cfg.model.point_cloud_range[3:])
    print(f"{args.frames} test frames, {args.curtains} curtains, detector {args.ckpt}, loop of +experiment={args.experiment} "
          f"(utility {loop.utility}, calibration {loop.calibration}, ground-truth planners shown {args.oracle_cars} cars)")
    print(f"{'planner':<28}{'returns/curtain':>16}{'on GT cars':>12}{'cars w/ LiDAR pt':>18}{'cars w/ curtain pt':>20}"
          f"{'of those w/o LiDAR pt':>23}{'(reached/cars)':>16}")
    aps = {}  # planner -> subset -> (moderate cars, [AP dict after k = 0..3])
    for name in args.planners:
        planner = make_planner(compose_config([f"planner={name}"], Path("/tmp/curtain_diagnostics")).planner, loop.device_model)
        n_ret = n_on = cars = cars_lidar = cars_curtain = hidden = hidden_reached = 0
        gts = {subset: [] for subset in SUBSETS}
        dts: list[list[dict]] = []  # per frame, the detections after 0..3 curtains
        gen = torch.Generator().manual_seed(0)
        for start in range(0, args.frames, 4):
            scenes = collate_scenes([dataset[i] for i in range(start, min(start + 4, args.frames))])
            shown = scenes
            if args.oracle_cars != "all":
                seen = seen_by(loop.initial_points(scenes.depth, scenes.camera), scenes)
                shown = keep_cars(scenes, seen if args.oracle_cars == "seen" else [~k for k in seen])
            steps = loop.run(detector, scenes.depth, scenes.camera, args.curtains, planner=planner, generator=gen, scenes=shown)
            first, last = steps[0].points, steps[-1].points  # the loop appends returns: last = first + curtains
            records = kitti_records(scenes, steps)
            for b in range(len(scenes)):
                car = torch.tensor([n == "Car" for n in scenes.names[b]], dtype=torch.bool)
                car &= ((scenes.boxes[b][:, :3] >= lo) & (scenes.boxes[b][:, :3] <= hi)).all(1)  # cars in range
                boxes = scenes.boxes[b][car]
                lidar, fused = first[first[:, 0] == b], last[last[:, 0] == b]
                in_lidar, in_fused = points_in_boxes(lidar[:, 1:4], boxes, 0.3), points_in_boxes(fused[:, 1:4], boxes, 0.3)  # (P, M), boxes grown by 0.3 m
                n_ret += len(fused) - len(lidar)
                n_on += int(in_fused.any(1).sum() - in_lidar.any(1).sum())
                seen, reached = in_lidar.any(0), in_fused.sum(0) > in_lidar.sum(0)
                cars += len(boxes)
                cars_lidar += int(seen.sum())
                cars_curtain += int(reached.sum())
                hidden += int((~seen).sum())
                hidden_reached += int((reached & ~seen).sum())
                gt, per_step = records[b][1]
                for subset, keep in car_subsets(boxes, seen, args.near_m, args.aligned_deg).items():
                    mask = np.zeros(len(car), dtype=bool)
                    mask[car.numpy()] = keep.numpy()
                    gts[subset].append(only(gt, mask))
                dts.append(per_step)
        curtains = args.curtains * args.frames
        print(f"{name:<28}{n_ret / curtains:>16.0f}{n_on / max(n_ret, 1):>12.1%}{cars_lidar / max(cars, 1):>18.1%}"
              f"{cars_curtain / max(cars, 1):>20.1%}{hidden_reached / max(hidden, 1):>23.1%}{f'{hidden_reached}/{hidden}':>16}")
        aps[name] = {subset: (counted_gt(gts[subset])["moderate"], [evaluate(gts[subset], [d[k] for d in dts]) for k in range(args.curtains + 1)])
                     for subset in SUBSETS}
    print(f"\n3D AP@0.5 moderate, R11 / R40, after 0..{args.curtains} curtains, on every car in range (all), on the cars the single beam saw (seen), on the cars in range "
          f"it missed (missed), nearer than {args.near_m:g} m (near) and at or beyond it (far), heading within "
          f"{args.aligned_deg:g} deg of the forward axis or its reverse (aligned) and not (oblique); every other car ignored")
    print(f"{'planner':<28}{'cars':>8}{'moderate':>10}" + "".join(f"{f'k={k}':>14}" for k in range(args.curtains + 1)))
    for name, by_subset in aps.items():
        for subset, (moderate, per_k) in by_subset.items():
            print(f"{name:<28}{subset:>8}{moderate:>10}" + "".join(f"{r[KEY + '/R11']:>8.1f} /{r[KEY + '/R40']:>5.1f}" for r in per_k))


if __name__ == "__main__":
    main()
