"""Does the error head know where its detector errs, better than the entropy does? Ranking and calibration of the maps.

    python benchmarks/error_head.py --ckpt results/streets/runs/errhead_schedule_vkitti/checkpoints/last.ckpt \\
        [--frames 100] [--experiment synthetic_gt_schedule_errors] [OVERRIDE ...]

On the first ``--frames`` test frames, the checkpoint's detector looks once (the single beam, no curtain). Its
detections and the ground truth give the target map the error head is trained on (``lc_active.error_map``: the cells
in the bird's-eye footprints of the missed cars, no detection at 3D IoU > 0.7, and of the false positives). Against it,
over every anchor-grid cell of every frame, two maps are scored: the error head's ``sigmoid(error_logits)`` and the
entropy the paper's planner maximises (mean over the anchor rotations). Printed: the share of error cells; each map's
ROC AUC for them (the chance that an error cell outranks a cell without error; 0.5 = no better than chance), also for
the missed cars' cells alone (all, those the first look has a point on, those it has none on) and the false
positives'; the share of the error cells in each map's top 1 % and 5 % of
cells; and, for the head, its mean predicted probability against the observed share (calibration). Issue 23, the first
curtain's aim (``results/findability.md``).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import torch

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import add_trained_loop_arguments, trained_loop  # noqa: E402

from lc_active.data.scene import collate_scenes  # noqa: E402
from lc_active.error_map import error_probability_map, error_split, error_target_map  # noqa: E402
from lc_active.geometry.boxes import points_in_boxes  # noqa: E402
from lc_active.lit_module import training_targets  # noqa: E402
from lc_active.uncertainty import entropy_map  # noqa: E402


def roc_auc(scores: torch.Tensor, labels: torch.Tensor) -> float:
    """The Mann-Whitney ROC AUC of ``scores`` (N,) for the positives of ``labels`` (N,) bool, ties counted half; NaN
    without positives or negatives."""
    pos, neg = int(labels.sum()), int((~labels).sum())
    if pos == 0 or neg == 0:
        return float("nan")
    _, inverse, counts = torch.unique(scores.double(), return_inverse=True, return_counts=True)
    counts = counts.double()
    first = torch.cumsum(counts, 0) - counts  # rank (0-based) of the first member of each tie group
    ranks = (first + (counts - 1) / 2.0 + 1.0)[inverse]  # mid-ranks, 1-based
    return float((ranks[labels].sum() - pos * (pos + 1) / 2.0) / (pos * neg))


def top_share(scores: torch.Tensor, labels: torch.Tensor, fraction: float) -> float:
    """Share of the positives among the ``fraction`` of cells with the highest scores (ties broken by position)."""
    k = max(1, int(round(fraction * scores.numel())))
    return float(labels[torch.topk(scores, k).indices].sum()) / max(1, int(labels.sum()))


def collect(detector, loop, dataset, frames: int) -> dict[str, torch.Tensor]:
    """Flattened over the cells of ``frames`` frames: ``head`` and ``entropy`` (N,) and the bool targets ``error``,
    ``missed`` (cells of missed cars), ``seen`` and ``unseen`` (of the missed cars the first look has at least one
    point on, box grown by 0.1 m, and of those it has none on) and ``fp`` (cells of false positives)."""
    out = {k: [] for k in ("head", "entropy", "error", "missed", "seen", "unseen", "fp")}
    with torch.no_grad():
        for start in range(0, frames, 4):
            scenes = collate_scenes([dataset[i] for i in range(start, min(start + 4, frames))])
            points = loop.initial_points(scenes.depth, scenes.camera)
            outputs = detector(points, len(scenes))
            detections = detector.predict(outputs)
            gts = training_targets(scenes.boxes, scenes.names, ("Car",))
            vans = training_targets(scenes.boxes, scenes.names, ("Van",))
            missed, fps = error_split(detections, gts, vans, detector.post_cfg["score_threshold"])
            hits = [points_in_boxes(points[points[:, 0] == b, 1:4].to(torch.float64), cars, 0.1).any(0) for b, cars in enumerate(missed)]
            seen = [cars[hit] for cars, hit in zip(missed, hits)]
            unseen = [cars[~hit] for cars, hit in zip(missed, hits)]
            errors = [torch.cat((m, f)) for m, f in zip(missed, fps)]  # the head's target (error_map.error_boxes)
            for key, boxes in (("error", errors), ("missed", missed), ("seen", seen), ("unseen", unseen), ("fp", fps)):
                out[key].append(error_target_map(boxes, detector.anchors))
            out["head"].append(error_probability_map(outputs))
            out["entropy"].append(entropy_map(outputs["cls_logits"]))
    return {k: torch.cat(v).flatten() if k in ("head", "entropy") else torch.cat(v).flatten().bool() for k, v in out.items()}


def report(rec: dict[str, torch.Tensor]) -> str:
    error = rec["error"]
    lines = [f"{rec['head'].numel()} cells, error cells {100 * float(error.float().mean()):.2f} % "
             f"(missed cars {100 * float(rec['missed'].float().mean()):.2f} %: with a point of the first look "
             f"{100 * float(rec['seen'].float().mean()):.2f} %, without {100 * float(rec['unseen'].float().mean()):.2f} %; "
             f"false positives {100 * float(rec['fp'].float().mean()):.2f} %)",
             "", "| map | AUC, all errors | AUC, missed cars | seen missed cars | unseen missed cars | AUC, false positives "
             "| errors in top 1 % | errors in top 5 % |", "|---|---|---|---|---|---|---|---|"]
    for name in ("head", "entropy"):
        s = rec[name]
        # each kind against the cells without any error
        aucs = [roc_auc(s, error)] + [roc_auc(s[kind | ~error], kind[kind | ~error])
                                      for kind in (rec["missed"], rec["seen"], rec["unseen"], rec["fp"])]
        lines.append(f"| {name} | " + " | ".join(f"{a:.3f}" for a in aucs)
                     + f" | {100 * top_share(s, error, 0.01):.1f} % | {100 * top_share(s, error, 0.05):.1f} % |")
    head = rec["head"]
    lines += ["", f"head calibration: mean predicted {100 * float(head.mean()):.2f} % against observed {100 * float(error.float().mean()):.2f} %"]
    order = torch.argsort(head, stable=True)  # bins by rank, so that tied predictions cannot fall into two bins
    for lo, hi in ((0.0, 0.5), (0.5, 0.9), (0.9, 0.99), (0.99, 1.0)):
        cells = order[int(lo * order.numel()):int(hi * order.numel())]
        lines.append(f"  cells ranked {100 * lo:.0f}-{100 * hi:.0f} % by the head: mean predicted {100 * float(head[cells].mean()):.2f} %, "
                     f"observed {100 * float(error[cells].float().mean()):.2f} % ({cells.numel()} cells)")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_trained_loop_arguments(parser, frames=100)
    parser.set_defaults(experiment="synthetic_gt_schedule_errors")
    args = parser.parse_args()
    if args.frames < 1:
        parser.error("--frames must be >= 1")
    torch.set_num_threads(1)
    _, datamodule, detector = trained_loop([f"+experiment={args.experiment}", *args.overrides], args.ckpt, "/tmp/error_head")
    if detector.error_head is None:
        sys.exit("error: the checkpoint's detector has no error head (train it with model.error_head=true)")
    dataset = datamodule.scenes.dataset("test")
    frames = min(args.frames, len(dataset))
    print(f"{frames} test frames of +experiment={args.experiment} {' '.join(args.overrides)}, the first look (no curtain), "
          f"detector {args.ckpt}")
    print(report(collect(detector, datamodule.loop, dataset, frames)))


if __name__ == "__main__":
    main()
