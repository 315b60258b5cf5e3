"""How much of its box residuals does a trained detector regress? Slopes of predicted on target residuals.

    python benchmarks/box_regression.py --ckpt results/claims_v3/runs/dp3_s0/checkpoints/last.ckpt [--frames 60] \\
        [--curtains 3 [--planner oracle]] [--experiment synthetic_unseen_factors] [OVERRIDE ...]

For the first ``--frames`` test frames, runs the loop with the checkpoint's detector for ``--curtains`` curtains (DP, or ``--planner``),
runs the detector once more on the final cloud and takes the anchors its training would call positive (the model's
own target assignment on the frame's cars). At those anchors it compares the predicted box-coder residuals with the
targets, channel by channel (x, y, z, l, w, h, yaw; the heading residual wrapped to [-90, 90) degrees, as the loss's
``sin(pred - target)`` is blind to half turns): the least-squares slope of predicted on target (1: the residual is
regressed; 0: the head outputs one value whatever the box) and the correlation, split by the number of the cloud's
points in the matched car (box grown by 0.1 m). Then, for the positives whose car has at least one point (where a
residual can be read off the cloud at all), by the car's heading (ego frame, modulo 180, 15 degree bins): the
anchors' headings, the median target and predicted heading residual. A detector whose heading slope is near 0
puts every box at its anchor's heading, so a car between two anchor headings gets a box turned away from it.
Last, for the cars with at least 3 points of the final cloud, aligned and oblique: how many a final detection
overlaps, how many it matches at 3D IoU >= 0.5, and the overlapping detections' median heading error. And for the
same cars, by the car's heading offset from the nearest anchor heading, the classifier's best score among the anchors
whose centre lies in the car's footprint, at that nearest anchor heading ("along") and at the others ("across"): a
detector that boxes a car across it scores the wrong anchor heading above the right one.
Issue 21's measurement (results/streets.md sections 9 and 22).
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import torch

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import add_trained_loop_arguments, aligned, compose_config, seen_cars, trained_loop  # noqa: E402

from lc_active.data.scene import collate_scenes  # noqa: E402
from lc_active.geometry.boxes import points_in_boxes  # noqa: E402
from lc_active.geometry.iou import bev_iou, iou_3d  # noqa: E402
from lc_active.models.second.targets import assign_targets, limit_period  # noqa: E402
from lc_active.planning.factory import make_planner  # noqa: E402

CHANNELS = ("x", "y", "z", "l", "w", "h", "yaw")
POINT_BINS = ((0, 1), (1, 10), (10, 50), (50, None))  # points of the cloud in the matched car: [lo, hi)


def half_turn(angle: torch.Tensor) -> torch.Tensor:
    """Radians wrapped to [-pi/2, pi/2): a heading residual as the sin-encoded loss sees it."""
    return limit_period(angle, 0.5, math.pi)


def slopes(pred: torch.Tensor, target: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """Per column of (N, C) predictions and targets: the least-squares slope of pred on target and their
    correlation, each (C,); NaN where a column of targets (or, for the correlation, of predictions) is constant."""
    p, t = pred - pred.mean(0), target - target.mean(0)
    cov, var_t, var_p = (p * t).sum(0), (t * t).sum(0), (p * p).sum(0)
    nan = torch.full_like(cov, float("nan"))
    slope = torch.where(var_t > 0, cov / var_t.clamp_min(1e-30), nan)
    corr = torch.where((var_t > 0) & (var_p > 0), cov / (var_t * var_p).clamp_min(1e-30).sqrt(), nan)
    return slope, corr


def collect(detector, loop, dataset, frames: int, curtains: int, planner=None) -> tuple[dict[str, torch.Tensor], list, list]:
    """At every positive anchor of the first ``frames`` frames: ``pred`` and ``target`` (N, 7) residuals (heading
    wrapped, :func:`half_turn`), ``points`` (N,) of the final cloud in the matched car, ``car_yaw`` (N,) its ego
    heading and ``anchor_yaw`` (N,) the anchor's (radians). Also, for every car in the detector's range with at
    least 3 points of the final cloud, ``(car yaw, best BEV IoU of a final detection, that detection's 3D IoU and
    yaw)`` (IoUs 0 and yaw NaN where there is no detection), and ``(car yaw, best score along, best score across)``
    (:func:`footprint_scores`). ``planner``: the curtains' (None: the loop's own)."""
    out = {k: [] for k in ("pred", "target", "points", "car_yaw", "anchor_yaw")}
    matches, scores = [], []
    anchors = detector.anchors.reshape(-1, 7)
    gen = torch.Generator().manual_seed(0)
    with torch.no_grad():
        for start in range(0, frames, 4):
            scenes = collate_scenes([dataset[i] for i in range(start, min(start + 4, frames))])
            last = loop.run(detector, scenes.depth, scenes.camera, curtains, planner=planner, generator=gen, scenes=scenes)[-1]
            cloud = last.points
            cars = [scenes.boxes[b][torch.tensor([n == "Car" for n in scenes.names[b]], dtype=torch.bool)]
                    for b in range(len(scenes))]
            outputs = detector(cloud, len(scenes))
            probs = torch.sigmoid(outputs["cls_logits"]).reshape(len(scenes), -1)
            for b, boxes in enumerate(cars):
                boxes = seen_cars(boxes, cloud[cloud[:, 0] == b, 1:4], detector.point_cloud_range)
                scores += list(zip(boxes[:, 6].tolist(), *(v.tolist() for v in footprint_scores(boxes, anchors, probs[b]))))
                found = last.detections[b]["boxes"].to(boxes.dtype)
                if len(boxes) and len(found):
                    bev, three = bev_iou(boxes, found), iou_3d(boxes, found)
                    best = bev.argmax(1)
                    rows = torch.arange(len(boxes))
                    matches += list(zip(boxes[:, 6].tolist(), bev[rows, best].tolist(), three[rows, best].tolist(),
                                        found[best, 6].tolist()))
                else:
                    matches += [(float(y), 0.0, 0.0, math.nan) for y in boxes[:, 6].tolist()]
            pred = outputs["box_preds"].reshape(len(scenes), -1, 7)
            t = assign_targets(anchors, cars, **detector.assign_cfg)
            for b, boxes in enumerate(cars):
                pos = torch.nonzero(t["labels"][b] == 1).flatten()
                if not len(pos):
                    continue
                car = t["matched_gt"][b, pos]
                mine = cloud[cloud[:, 0] == b, 1:4]
                inside = points_in_boxes(mine, boxes, 0.1).sum(0)  # (M,) points per car
                p, g = pred[b, pos].clone(), t["reg_targets"][b, pos].clone()
                p[:, 6], g[:, 6] = half_turn(p[:, 6]), half_turn(g[:, 6])
                out["pred"].append(p)
                out["target"].append(g)
                out["points"].append(inside[car])
                out["car_yaw"].append(boxes[car, 6])
                out["anchor_yaw"].append(anchors[pos, 6])
    return {k: torch.cat(v) for k, v in out.items()}, matches, scores


def footprint_scores(boxes: torch.Tensor, anchors: torch.Tensor, probs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """For (M, 7) ego boxes, (A, 7) anchors and their (A,) car probabilities: the best probability among the anchors
    whose BEV centre lies in each box's footprint, at the anchor heading nearest the box's (modulo 180 degrees, "along")
    and at the other headings ("across"); (M,) each, 0 where no anchor centre lies in the footprint."""
    d = anchors[None, :, :2] - boxes[:, None, :2].to(anchors.dtype)
    c, s = torch.cos(boxes[:, 6:7]).to(d.dtype), torch.sin(boxes[:, 6:7]).to(d.dtype)
    inside = ((c * d[..., 0] + s * d[..., 1]).abs() <= boxes[:, 3:4] / 2) & ((-s * d[..., 0] + c * d[..., 1]).abs() <= boxes[:, 4:5] / 2)
    off = half_turn(anchors[None, :, 6] - boxes[:, None, 6].to(anchors.dtype)).abs()
    along = off <= off.masked_fill(~inside, math.inf).min(1, keepdim=True).values + 1e-6
    probs = probs[None].expand(len(boxes), -1)
    return (probs * (inside & along)).max(1).values, (probs * (inside & ~along)).max(1).values


def score_report(scores: list, rotations: tuple[float, ...] = (0.0, math.pi / 2)) -> str:
    """By the anchor heading nearest the car's (of ``rotations``, radians) and the car's offset from it, the median best
    score along and across (:func:`footprint_scores`) and how many cars score higher across than along."""
    lines = ["the same cars: best car score among the anchors centred in the car's footprint, at the anchor heading "
             "nearest the car's (along) and at the others (across)",
             f"{'nearest anchor':<16}{'offset':<12}{'cars':>6}{'median along':>14}{'median across':>15}{'across > along':>16}"]
    nearest = []  # (index of the nearest anchor heading, offset from it in degrees) per car
    for m in scores:
        offsets = [abs(math.degrees(float(half_turn(torch.tensor(m[0] - r))))) for r in rotations]
        nearest.append(min(enumerate(offsets), key=lambda io: io[1]))
    for i, r in enumerate(rotations):
        for lo, hi in ((0, 15), (15, 30), (30, 45)):
            mine = [m for m, (j, o) in zip(scores, nearest) if j == i and lo <= o and (o < hi or hi == 45)]
            along, across = (f"{sorted(m[k] for m in mine)[len(mine) // 2]:.2f}" if mine else "-" for k in (1, 2))
            lines.append(f"{f'{round(math.degrees(r))} deg':<16}{f'{lo}-{hi} deg':<12}{len(mine):>6}{along:>14}{across:>15}"
                         f"{sum(m[2] > m[1] for m in mine):>16}")
    return "\n".join(lines)


def match_report(matches: list) -> str:
    """Per heading class (aligned within 22.5 degrees of the ego's axis or its reverse, oblique the rest), what the
    final detections make of the cars with points: how many a detection overlaps (BEV IoU > 0.1), how many of
    those it matches at 3D IoU >= 0.5, the median heading error of the overlapping detections, and how many of them
    stand across the car (heading error above 60 degrees: the box turned a right angle from it)."""
    lines = ["cars in range with >= 3 points of the final cloud, against the final detection of best BEV IoU",
             f"{'cars':<10}{'count':>7}{'overlapped':>12}{'3D IoU>=0.5':>13}{'median |heading error|':>24}{'across (> 60 deg)':>19}"]
    for name in ("aligned", "oblique"):
        mine = [m for m in matches if bool(aligned(torch.tensor(m[0]))) == (name == "aligned")]
        hit = [m for m in mine if m[1] > 0.1]
        err = sorted(abs(math.degrees(float(half_turn(torch.tensor(m[3] - m[0]))))) for m in hit)
        median = f"{err[len(err) // 2]:.1f} deg" if err else "-"
        across = sum(e > 60.0 for e in err)
        lines.append(f"{name:<10}{len(mine):>7}{len(hit):>12}{sum(m[2] >= 0.5 for m in hit):>13}{median:>24}{across:>19}")
    return "\n".join(lines)


def report(rec: dict[str, torch.Tensor]) -> str:
    lines = [f"{len(rec['pred'])} positive anchors; slope (correlation) of predicted on target residual, 1 = regressed",
             f"{'points in car':<16}{'anchors':>8}" + "".join(f"{c:>14}" for c in CHANNELS)]
    for lo, hi in ((0, None), *POINT_BINS):
        keep = (rec["points"] >= lo) & (rec["points"] < (hi if hi is not None else math.inf))
        name = "all" if (lo, hi) == (0, None) else (f"{lo}+" if hi is None else (f"{lo}" if hi == lo + 1 else f"{lo}-{hi - 1}"))
        if int(keep.sum()) < 3:
            lines.append(f"{name:<16}{int(keep.sum()):>8}")
            continue
        s, r = slopes(rec["pred"][keep], rec["target"][keep])
        lines.append(f"{name:<16}{int(keep.sum()):>8}" + "".join(f"{a:>8.2f} ({b:.2f})" for a, b in zip(s.tolist(), r.tolist())))
    lines += ["", "positives whose car has a point, by the car's heading (ego, modulo 180 deg): anchors per anchor "
                  "heading, median target / predicted heading residual (deg)",
              f"{'car heading':<14}{'anchors':>8}  {'anchor headings':<24}{'target':>8}{'predicted':>11}"]
    car = torch.rad2deg(half_turn(rec["car_yaw"]))
    for lo in range(-90, 90, 15):
        keep = (car >= lo) & (car < lo + 15) & (rec["points"] > 0)
        if not keep.any():
            continue
        heads = torch.rad2deg(half_turn(rec["anchor_yaw"][keep])).round().long()
        counts = ", ".join(f"{int(h)}: {int((heads == h).sum())}" for h in heads.unique())
        tgt, prd = (torch.rad2deg(rec[k][keep, 6]).median().item() for k in ("target", "pred"))
        lines.append(f"[{lo:4d}, {lo + 15:4d}) {int(keep.sum()):>8}  {counts:<24}{tgt:>8.1f}{prd:>11.1f}")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_trained_loop_arguments(parser, frames=60)
    parser.add_argument("--curtains", type=int, default=0, help="curtains before the detector's last look")
    parser.add_argument("--planner", default=None, help="the curtains' planner config (default: the experiment's, DP)")
    args = parser.parse_args()
    if args.frames < 1 or args.curtains < 0:
        parser.error("--frames must be >= 1 and --curtains >= 0")
    torch.set_num_threads(1)
    _, datamodule, detector = trained_loop([f"+experiment={args.experiment}", *args.overrides], args.ckpt, "/tmp/box_regression")
    dataset = datamodule.scenes.dataset("test")
    frames = min(args.frames, len(dataset))
    planner = None if args.planner is None else make_planner(
        compose_config([f"planner={args.planner}"], Path("/tmp/box_regression")).planner, datamodule.loop.device_model)
    print(f"{frames} test frames of +experiment={args.experiment} {' '.join(args.overrides)}, {args.curtains} "
          f"{args.planner or 'DP'} curtains, "
          f"detector {args.ckpt} (anchor headings {[round(math.degrees(r)) for r in detector.anchors[:, 0, 0, 6].tolist()]}, "
          f"matching {detector.assign_cfg.get('matching', 'nearest_bev')})")
    rec, matches, scores = collect(detector, datamodule.loop, dataset, frames, args.curtains, planner)
    print(report(rec))
    print()
    print(match_report(matches))
    print()
    print(score_report(scores, tuple(detector.anchors[:, 0, 0, 6].tolist())))


if __name__ == "__main__":
    main()
