"""Do a trained detector's features tell a car's heading? A linear probe on the features its class head reads.

    python benchmarks/heading_probe.py --ckpt results/streets/runs/v5_aug_long_ddp2_vkitti/checkpoints/last.ckpt \\
        [OVERRIDE ...] [--fit-worlds avenue oldtown suburb arterial] [--fit-frames 60] [--worlds test factor_parking] \\
        [--frames 100] [--curtains 1 --planner oracle]

(the overrides before the list options, which would take them as worlds).

The class head is a 1x1 convolution: at each BEV cell it reads the RPN's feature vector there (C channels) and gives
one logit per anchor heading. For every car in range with at least 3 points of the 0-curtain cloud (the single beam),
this takes the feature vector of the cell holding the car's centre, on the cloud after ``--curtains`` curtains (0: the
first look itself; with ``--planner oracle`` ground-truth curtains put more points on the same cars), and the car's
nearest anchor heading (modulo 180 degrees: its class). Two readers of the same vectors then pick a heading per car:

* **the head**: the anchor heading whose logit at that cell is highest (what decides which box the detector keeps);
* **a probe**: a multinomial logistic regression fitted (class-balanced, L2) on the cars of the training worlds
  (``--fit-worlds``, the first ``--fit-frames`` frames of each), then read on the cars of ``--worlds``; the same fit
  without the class weights (**plain**: it maximises the accuracy, as the head's training does, so its accuracy against
  the head's says whether the head reads all a linear reader can); and a balanced probe fitted on one half of each
  evaluated world's cars and read on the other half (**2-fold**), which says whether the information is in the
  features at all when the probe does not have to carry over from the training worlds.

Printed per world and class: cars, and the share whose heading each reader picks right (recall), and over all cars
(accuracy). A probe that picks the crossing cars' heading where the head does not, at no cost to the aligned cars, says
the features carry it and the head fails to read it (its per-heading binary targets, their imbalance); a probe that
only trades aligned cars for crossing ones says the features hold no more than the head reads. Issue 21
(results/streets.md section 24).
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import torch

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import add_trained_loop_arguments, compose_config, seen_cars, trained_loop  # noqa: E402

from lc_active.data.scene import collate_scenes  # noqa: E402
from lc_active.models.second.targets import limit_period  # noqa: E402
from lc_active.planning.factory import make_planner  # noqa: E402


def nearest_heading(yaw: torch.Tensor, rotations: torch.Tensor) -> torch.Tensor:
    """(N,) ego yaws and (R,) anchor headings (radians) -> (N,) index of the nearest heading modulo 180 degrees."""
    return limit_period(yaw[:, None] - rotations[None, :], 0.5, math.pi).abs().argmin(1)


def car_cells(detector, loop, dataset, frames: int, curtains: int = 0, planner=None) -> dict[str, torch.Tensor]:
    """For every car in the detector's range with >= 3 points of the 0-curtain cloud (the first look) in the first
    ``frames`` frames: ``features`` (N, C) the RPN output at the BEV cell holding its centre, ``logits`` (N, R) the class
    head's there, on the cloud after ``curtains`` curtains (``planner``'s; None: the loop's own), and ``label`` (N,) its
    nearest anchor heading's index. The cars are the first look's at any curtain count, so counts compare on the same
    cars."""
    captured = {}
    hook = detector.rpn.register_forward_hook(lambda module, inputs, output: captured.__setitem__("rpn", output))
    x0, y0, _, x1, y1, _ = detector.point_cloud_range
    rotations = detector.anchors[:, 0, 0, 6]
    ny, nx = detector.anchors.shape[1:3]
    out = {k: [] for k in ("features", "logits", "label")}
    gen = torch.Generator().manual_seed(0)
    try:
        with torch.no_grad():
            for start in range(0, frames, 4):
                scenes = collate_scenes([dataset[i] for i in range(start, min(start + 4, frames))])
                steps = loop.run(detector, scenes.depth, scenes.camera, curtains, planner=planner, generator=gen, scenes=scenes)
                first, cloud = steps[0].points, steps[-1].points
                logits = detector(cloud, len(scenes))["cls_logits"]  # (B, R, NY, NX)
                for b in range(len(scenes)):
                    cars = scenes.boxes[b][torch.tensor([n == "Car" for n in scenes.names[b]], dtype=torch.bool)]
                    cars = seen_cars(cars, first[first[:, 0] == b, 1:4], detector.point_cloud_range)
                    i = ((cars[:, 0] - x0) / (x1 - x0) * nx).long().clamp(0, nx - 1)
                    j = ((cars[:, 1] - y0) / (y1 - y0) * ny).long().clamp(0, ny - 1)
                    out["features"].append(captured["rpn"][b, :, j, i].T)
                    out["logits"].append(logits[b, :, j, i].T)
                    out["label"].append(nearest_heading(cars[:, 6], rotations))
    finally:
        hook.remove()
    return {k: torch.cat(v) for k, v in out.items()}


def fit_probe(features: torch.Tensor, label: torch.Tensor, classes: int, balanced: bool = True, l2: float = 1e-3,
              steps: int = 200):
    """A multinomial logistic regression on standardised features (LBFGS), each class weighted by the inverse of its
    count (``balanced``: it then maximises the mean recall) or not (it then maximises the accuracy, as the head's
    training does); returns ``predict(x) -> (N,)``."""
    mean, std = features.mean(0), features.std(0).clamp_min(1e-6)
    x = (features - mean) / std
    counts = torch.bincount(label, minlength=classes).clamp_min(1).to(x.dtype)
    weight = counts.sum() / (classes * counts) if balanced else torch.ones_like(counts)
    w = torch.zeros((x.shape[1], classes), dtype=x.dtype, requires_grad=True)
    b = torch.zeros(classes, dtype=x.dtype, requires_grad=True)
    opt = torch.optim.LBFGS([w, b], max_iter=steps, line_search_fn="strong_wolfe")

    def closure():
        opt.zero_grad()
        loss = torch.nn.functional.cross_entropy(x @ w + b, label, weight=weight) + l2 * (w * w).sum()
        loss.backward()
        return loss

    opt.step(closure)
    w, b = w.detach(), b.detach()
    return lambda f: (((f - mean) / std) @ w + b).argmax(1)


def two_fold(features: torch.Tensor, label: torch.Tensor, classes: int) -> torch.Tensor:
    """(N,) predictions, each car's from a probe fitted on the other half (cars alternately split)."""
    pred = torch.empty_like(label)
    halves = torch.arange(len(label)) % 2
    for h in (0, 1):
        fit = halves != h
        pred[~fit] = fit_probe(features[fit], label[fit], classes)(features[~fit])
    return pred


def recall_table(name: str, label: torch.Tensor, readers: dict[str, torch.Tensor], rotations: list[int]) -> list[str]:
    """One line per class (its cars and each reader's recall, %) and one over all cars (each reader's accuracy, %):
    ``label`` (N,) class indices, ``readers`` name -> (N,) predicted classes, ``rotations`` the classes' degrees."""
    lines = []
    for c, deg in enumerate(rotations):
        mine = label == c
        row = "".join(f"{100 * (pred[mine] == c).float().mean().item() if mine.any() else float('nan'):>14.1f}"
                      for pred in readers.values())
        lines.append(f"{name:<16}{f'{deg} deg':<10}{int(mine.sum()):>6}{row}")
    row = "".join(f"{100 * (pred == label).float().mean().item():>14.1f}" for pred in readers.values())
    lines.append(f"{name:<16}{'all':<10}{len(label):>6}{row}")
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_trained_loop_arguments(parser, frames=100)  # --frames: of each evaluated world
    parser.set_defaults(experiment="synthetic_unseen_factors")
    parser.add_argument("--fit-worlds", nargs="+", default=["avenue", "oldtown", "suburb", "arterial"])
    parser.add_argument("--fit-frames", type=int, default=60, help="frames of each fit world")
    parser.add_argument("--worlds", nargs="+", default=["test", "factor_parking"], help="worlds the probe is read on")
    parser.add_argument("--curtains", type=int, default=0, help="curtains before the features are read (all worlds)")
    parser.add_argument("--planner", default=None, help="the curtains' planner config (default: the experiment's, DP)")
    args = parser.parse_args()
    if args.fit_frames < 1 or args.frames < 1 or args.curtains < 0:
        parser.error("--fit-frames and --frames must be >= 1, --curtains >= 0")
    torch.set_num_threads(1)

    def cells(world: str, frames: int) -> dict[str, torch.Tensor]:
        _, datamodule, detector = trained_loop([f"+experiment={args.experiment}", f"data.test_dataset.worlds=[{world}]",
                                                *args.overrides], args.ckpt, "/tmp/heading_probe")
        dataset = datamodule.scenes.dataset("test")
        planner = None if args.planner is None else make_planner(
            compose_config([f"planner={args.planner}"], Path("/tmp/heading_probe")).planner, datamodule.loop.device_model)
        rec = car_cells(detector, datamodule.loop, dataset, min(frames, len(dataset)), args.curtains, planner)
        rec["rotations"] = detector.anchors[:, 0, 0, 6]
        return rec

    fit = [cells(w, args.fit_frames) for w in args.fit_worlds]
    rotations = fit[0]["rotations"]
    classes = len(rotations)
    degrees = [round(math.degrees(r)) for r in rotations.tolist()]
    fit = {k: torch.cat([r[k] for r in fit]) for k in ("features", "logits", "label")}
    probe = fit_probe(fit["features"], fit["label"], classes)
    plain = fit_probe(fit["features"], fit["label"], classes, balanced=False)

    def readers(rec: dict[str, torch.Tensor]) -> dict[str, torch.Tensor]:
        return {"head": rec["logits"].argmax(1), "probe": probe(rec["features"]), "plain": plain(rec["features"]),
                "2-fold": two_fold(rec["features"], rec["label"], classes)}

    print(f"detector {args.ckpt} {' '.join(args.overrides)}; anchor headings {degrees}; {args.curtains} "
          f"{args.planner or 'DP'} curtains; cars with >= 3 points of the first look; probe fitted on "
          f"{len(fit['label'])} cars of {args.fit_frames} frames of each of {args.fit_worlds}")
    print("recall (%): the share of a class's cars whose nearest anchor heading the reader picks")
    lines = [f"{'world':<16}{'class':<10}{'cars':>6}{'head':>14}{'probe':>14}{'probe, plain':>14}{'probe, 2-fold':>14}"]
    lines += recall_table("fit worlds", fit["label"], readers(fit), degrees)
    for world in args.worlds:
        rec = cells(world, args.frames)
        lines += recall_table(world, rec["label"], readers(rec), degrees)
    print("\n".join(lines))


if __name__ == "__main__":
    main()
