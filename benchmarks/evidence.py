"""Do curtain returns act as evidence? Recall of easy cars and false positives, before and after curtains.

    python benchmarks/evidence.py --ckpt CKPT_OR_SHIPPED_NAME [--planner oracle] [--curtains 1] [--frames 80] [--split test]
                                  [overrides ...]

For the first frames of ``--split`` (the held-out test world; ``train`` / ``val``: the worlds the detector trained
and was validated on) of the configured data, default the synthetic main job), runs the loop with the
checkpoint's detector for ``--curtains`` curtains of ``--planner`` and prints, after 0..K curtains: the share of the
*easy* GT cars (unoccluded, 2D box >= 40 px at native resolution) found by a detection at BEV IoU >= 0.5 and
at any overlap (>= 0.1), detections per frame, "loose" boxes per frame (on a GT car at BEV IoU 0.1-0.5: a false
positive at IoU 0.5, or a second box on the car), and false positives per frame (score >= 0.5, no overlap with any
GT Car), split by whether they lie on another labelled object (Van, Truck, Pedestrian, DontCare) or on
unlabelled structure (walls, medians, poles, trees, the ground), with the mean number of single-beam points and of
curtain returns inside the latter (box grown by 0.3 m), the share of them with no point at all, and their mean
score. Then, for the GT cars in the detector's range,
split into those the curtain reached (at least one of its returns inside the box grown by 0.3 m) and those it
missed, and by whether they count at moderate (2D height >= 25 px at native resolution, occlusion <= 1,
truncation <= 0.3): the share found (a detection at BEV IoU >= 0.5) before and after the curtains, and the mean
score of the best such detection (0 when none). If curtain returns on a car are evidence of that car, the
reached cars' share and score rise. Last, the reached moderate cars split by heading (aligned with the ego's axis
within 22.5 degrees, or oblique) and by whether the single beam saw them (>= 3 of its points in the box) or missed
them: which of them a curtain turns into detections.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import torch

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import aligned, compose_config, trained_loop  # noqa: E402

from lc_active.data.scene import collate_scenes  # noqa: E402
from lc_active.geometry.boxes import points_in_boxes  # noqa: E402
from lc_active.geometry.iou import bev_iou  # noqa: E402
from lc_active.planning.factory import make_planner  # noqa: E402


def best_overlap(a: torch.Tensor, b: torch.Tensor, dim: int) -> torch.Tensor:
    """max BEV IoU of each box of ``a`` (dim=1) or ``b`` (dim=0) against the other set; 0 if it is empty."""
    if len(a) == 0 or len(b) == 0:
        return torch.zeros(len(a) if dim == 1 else len(b), dtype=torch.float64)
    return bev_iou(a.double(), b.double()).amax(dim)


def batch_statistics(detector: torch.nn.Module) -> None:
    """Drop the running statistics of every BatchNorm layer of ``detector``: without them a layer normalises with
    the statistics of the current batch, in eval mode too (the loop runs the detector in eval mode)."""
    for m in detector.modules():
        if isinstance(m, torch.nn.modules.batchnorm._BatchNorm):
            m.track_running_stats, m.running_mean, m.running_var = False, None, None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--ckpt", required=True)
    parser.add_argument("--planner", default="oracle")
    parser.add_argument("--curtains", type=int, default=1)
    parser.add_argument("--frames", type=int, default=80)
    parser.add_argument("--split", default="test", choices=("train", "val", "test"))
    parser.add_argument("--bn-batch-stats", action="store_true",
                        help="diagnostic: BatchNorm normalises with each evaluated batch's statistics (4 frames), not the running ones")
    parser.add_argument("overrides", nargs="*", default=["+experiment=synthetic_3curtains"])
    args = parser.parse_args()
    torch.set_num_threads(1)
    _, datamodule, detector = trained_loop(args.overrides, args.ckpt, "/tmp/evidence")
    if args.bn_batch_stats:
        batch_statistics(detector)
    dataset = datamodule.scenes.dataset(args.split)
    loop = datamodule.loop
    planner = make_planner(compose_config([*args.overrides, f"planner={args.planner}"], Path("/tmp/evidence")).planner, loop.device_model)
    n = min(args.frames, len(dataset))
    K = args.curtains
    rows = [dict(easy=0, found=0, touched=0, dets=0, loose=0, fp_labelled=0, fp_other=0, fp_lidar=0, fp_returns=0, fp_empty=0, fp_score=0.0)
            for _ in range(K + 1)]
    # the cars in range the curtain reached (>= 1 of its returns in the box grown by 0.3 m) and those it missed:
    # found (a detection at BEV IoU >= 0.5) after 0 and after 1 curtain
    lo, hi = detector.voxelizer.point_cloud_range[:3], detector.voxelizer.point_cloud_range[3:]
    reach = {f"{r}, {c}": [0, 0, 0, 0.0, 0.0] for r in ("reached", "missed") for c in ("moderate", "not moderate")}
    # per group: cars, found before, found after, summed best score before / after (0 when not found); then the
    # reached moderate cars by heading (aligned / oblique, common.aligned) and by the single beam (>= 3 of its points
    # in the box: "seen", else "missed")
    split = {f"{h}, beam {v}": [0, 0, 0, 0.0, 0.0] for h in ("aligned", "oblique") for v in ("seen", "missed")}
    for start in range(0, n, 4):
        scenes = collate_scenes([dataset[i] for i in range(start, min(start + 4, n))])
        steps = loop.run(detector, scenes.depth, scenes.camera, K, planner=planner, generator=torch.Generator().manual_seed(0), scenes=scenes)
        for b in range(len(scenes)):
            car = torch.tensor([name == "Car" for name in scenes.names[b]], dtype=torch.bool)
            gt = scenes.boxes[b][car]
            gt = gt[((gt[:, :3] >= torch.tensor(lo)) & (gt[:, :3] <= torch.tensor(hi))).all(1)]
            returns = steps[K].points[steps[0].points.shape[0]:]  # the loop appends every curtain's returns
            returns = returns[returns[:, 0] == b, 1:4]
            in_range = ((scenes.boxes[b][:, :3] >= torch.tensor(lo)) & (scenes.boxes[b][:, :3] <= torch.tensor(hi))).all(1)
            keep = car & in_range
            height = (scenes.bbox2d[b][keep, 3] - scenes.bbox2d[b][keep, 1] + 1) / scenes.image_scale
            moderate = (height >= 25) & (scenes.occluded[b][keep] <= 1) & (scenes.truncated[b][keep] <= 0.3)
            hit = points_in_boxes(returns.double(), gt.double(), 0.3).any(0) if len(gt) else torch.zeros(0, dtype=torch.bool)
            found, score = [], []
            for k in (0, K):
                dets = steps[k].detections[b]
                if len(gt) and len(dets["boxes"]):
                    iou = bev_iou(gt.double(), dets["boxes"].double())  # (M, D)
                    match = iou >= 0.5
                    found.append(match.any(1))
                    score.append(torch.where(match, dets["scores"].double().unsqueeze(0), 0.0).amax(1))
                else:
                    found.append(torch.zeros(len(gt), dtype=torch.bool))
                    score.append(torch.zeros(len(gt), dtype=torch.float64))
            beam = steps[0].points[steps[0].points[:, 0] == b, 1:4]
            seen = points_in_boxes(beam.double(), gt.double(), 0.0).sum(0) >= 3 if len(gt) else torch.zeros(0, dtype=torch.bool)
            along = aligned(gt[:, 6])
            groups = [(reach[f"{r}, {c}"], rsel & csel) for r, rsel in (("reached", hit), ("missed", ~hit))
                      for c, csel in (("moderate", moderate), ("not moderate", ~moderate))]
            groups += [(split[f"{h}, beam {v}"], hit & moderate & hsel & vsel)
                       for h, hsel in (("aligned", along), ("oblique", ~along)) for v, vsel in (("seen", seen), ("missed", ~seen))]
            for row, sel in groups:
                row[0] += int(sel.sum())
                row[1] += int((found[0] & sel).sum())
                row[2] += int((found[1] & sel).sum())
                row[3] += float(score[0][sel].sum())
                row[4] += float(score[1][sel].sum())
        n_lidar = steps[0].points.shape[0]
        for k, step in enumerate(steps):
            for b in range(len(scenes)):
                car = torch.tensor([name == "Car" for name in scenes.names[b]], dtype=torch.bool)
                gt, others = scenes.boxes[b][car], scenes.boxes[b][~car]
                height = (scenes.bbox2d[b][car, 3] - scenes.bbox2d[b][car, 1] + 1) / scenes.image_scale
                easy = (scenes.occluded[b][car] == 0) & (height >= 40)
                boxes, scores = step.detections[b]["boxes"], step.detections[b]["scores"]
                best = best_overlap(gt, boxes, 1)
                fp = (best_overlap(gt, boxes, 0) < 0.1) & (scores >= 0.5)
                on_labelled = best_overlap(others, boxes, 0) >= 0.1
                r = rows[k]
                r["easy"] += int(easy.sum())
                r["found"] += int((easy & (best >= 0.5)).sum())
                r["touched"] += int((easy & (best >= 0.1)).sum())
                r["dets"] += len(boxes)
                on_car = best_overlap(gt, boxes, 0)
                r["loose"] += int(((on_car >= 0.1) & (on_car < 0.5)).sum())  # on a car, but below IoU 0.5: a FP at 0.5
                fp_other = fp & ~on_labelled
                r["fp_labelled"] += int((fp & on_labelled).sum())
                r["fp_other"] += int(fp_other.sum())
                mine = step.points[:, 0] == b
                inside = points_in_boxes(step.points[mine, 1:4].double(), boxes[fp_other].double(), 0.3)  # (P, F)
                is_lidar = mine.nonzero()[:, 0] < n_lidar  # the loop appends returns after the single-beam points
                r["fp_lidar"] += int(inside[is_lidar].sum())
                r["fp_returns"] += int(inside[~is_lidar].sum())
                r["fp_empty"] += int((~inside.any(0)).sum())
                r["fp_score"] += float(scores[fp_other].sum())
    print(f"{n} {args.split} frames, detector {args.ckpt}, {K} curtain(s) by {args.planner}")
    print(f"{'curtains':>8}{'easy cars':>10}{'found IoU>=0.5':>16}{'any overlap':>13}{'dets/frame':>12}"
          f"{'loose boxes/frame':>19}{'FP/frame on labelled':>22}{'FP/frame elsewhere':>20}"
          f"{'  (its LiDAR pts, returns, empty, score)':>41}")
    for k, r in enumerate(rows):
        print(f"{k:>8}{r['easy']:>10}{r['found'] / max(r['easy'], 1):>16.1%}{r['touched'] / max(r['easy'], 1):>13.1%}"
              f"{r['dets'] / n:>12.2f}{r['loose'] / n:>19.2f}{r['fp_labelled'] / n:>22.2f}{r['fp_other'] / n:>20.2f}"
              f"{r['fp_lidar'] / max(r['fp_other'], 1):>14.1f}{r['fp_returns'] / max(r['fp_other'], 1):>10.1f}"
              f"{r['fp_empty'] / max(r['fp_other'], 1):>7.0%}{r['fp_score'] / max(r['fp_other'], 1):>10.2f}")


    print(f"\n{'cars in range, curtains':<30}{'cars':>6}{'found before':>14}{f'found after {K} curtain(s)':>23}"
          f"{'mean score before':>19}{'after':>7}")
    for title, table in (("", reach), ("\nreached, moderate, by heading and single beam", split)):
        print(title)
        for key, (cars, before, after, s0, s1) in table.items():
            c = max(cars, 1)
            print(f"{key:<30}{cars:>6}{before / c:>14.1%}{after / c:>23.1%}{s0 / c:>19.3f}{s1 / c:>7.3f}")


if __name__ == "__main__":
    main()
