"""Which anchor headings does a training set teach? Positive anchors per anchor heading, model-free.

    python benchmarks/anchor_positives.py [OVERRIDE ...] [--frames 400] [--draws 3] \\
        [--augmentations none second second_full ...]

(the Hydra overrides first: ``--augmentations`` takes every word after it)

For the first ``--frames`` frames of the training split (spread over its worlds), assigns the detector's anchors to
the frame's cars exactly as the training loss does (``model.assign_cfg``: SECOND's matching and thresholds), after each
named training augmentation (``conf/augmentation/<name>``, applied to the boxes alone, ``--draws`` times per frame;
``none``: the boxes as generated; ``NAME:rotation=DEG`` turns each object by U[-DEG, DEG] in an ``objects`` or
``second_full`` chain), and counts the positives at each anchor heading, and the cars by the anchor heading nearest
theirs. The classifier of an anchor heading learns what its positives show: an anchor heading with few positives
scores low wherever it stands (issue 21, ``results/streets.md`` section 22).
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import replace
from pathlib import Path

import torch
from hydra.utils import instantiate

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import compose_config, config_and_split  # noqa: E402

from lc_active.data.scene import collate_scenes  # noqa: E402
from lc_active.models.second.targets import assign_targets  # noqa: E402

SCRATCH = "/tmp/anchor_positives"


def augmentation(name: str, overrides: list[str]):
    """The training augmentation ``name`` (``none``, a ``conf/augmentation`` name, optionally ``:rotation=DEG`` for the
    per-object turn) composed with ``overrides`` and instantiated as ``lc_active.train`` would, or None."""
    if name == "none":
        return None
    group, _, turn = name.partition(":rotation=")
    extra = [f"augmentation={group}"]
    if turn:
        extra.append(("augmentation.steps.0.rotation_deg=" if group == "second_full" else "augmentation.rotation_deg=") + turn)
    return instantiate(compose_config([*overrides, *extra], Path(SCRATCH)).augmentation)


def by_heading(anchors: torch.Tensor, boxes: torch.Tensor, assign_cfg: dict) -> tuple[torch.Tensor, torch.Tensor]:
    """For (R, NY, NX, 7) anchors and one frame's (M, 7) ego car boxes: (R,) positive anchors at each anchor heading
    (the training loss's assignment) and (R,) cars whose heading is nearest each anchor heading (modulo 180 degrees)."""
    rotations = anchors[:, 0, 0, 6]
    labels = assign_targets(anchors.reshape(-1, 7), [boxes], **assign_cfg)["labels"][0].reshape(len(rotations), -1)
    off = torch.remainder(boxes[:, None, 6] - rotations[None].to(boxes.dtype) + math.pi / 2, math.pi) - math.pi / 2
    return (labels == 1).sum(1), torch.bincount(off.abs().argmin(1), minlength=len(rotations))


def count(anchors: torch.Tensor, assign_cfg: dict, frames: list, augment, draws: int, seed: int = 0) -> tuple[torch.Tensor, torch.Tensor]:
    """(R,) positive anchors and (R,) cars by nearest anchor heading (:func:`by_heading`), summed over ``frames``
    (one-frame ``SceneBatch`` each), each ``draws`` times through ``augment`` (once, as generated, if None)."""
    positives = cars = 0
    gen = torch.Generator().manual_seed(seed)
    for scenes in frames:
        for _ in range(draws if augment is not None else 1):
            s = scenes if augment is None else augment(torch.zeros(0, 5), scenes, gen)[1]
            p, c = by_heading(anchors, s.boxes[0][torch.tensor([n == "Car" for n in s.names[0]], dtype=torch.bool)], assign_cfg)
            positives, cars = positives + p, cars + c
    return positives, cars


def share(counts: torch.Tensor, i: int) -> str:
    return f"{int(counts[i])} ({100 * float(counts[i]) / max(float(counts.sum()), 1):.1f} %)"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--frames", type=int, default=400)
    parser.add_argument("--draws", type=int, default=3, help="augmentation draws per frame")
    parser.add_argument("--augmentations", nargs="+", default=["none", "second", "second_full", "second_full:rotation=90"])
    parser.add_argument("overrides", nargs="*", help="Hydra overrides of conf/train.yaml (e.g. relief=vkitti)")
    args = parser.parse_args()
    if args.frames < 1 or args.draws < 1:
        parser.error("--frames and --draws must be >= 1")
    torch.set_num_threads(1)
    overrides = ["+experiment=synthetic_3curtains", *args.overrides]
    cfg, dataset = config_and_split(overrides, "train", SCRATCH)
    frames = min(args.frames, len(dataset))
    step = max(len(dataset) // frames, 1)
    # each frame read once, its depth map dropped (the augmentations and the assignment read only the labels)
    scenes = [replace(s, depth=s.depth[:, :1, :1]) for s in (collate_scenes([dataset[i]]) for i in range(0, step * frames, step))]
    model = instantiate(cfg.model)
    rotations = [round(math.degrees(r)) for r in model.anchors[:, 0, 0, 6].tolist()]
    lines = [f"{frames} training frames of +experiment=synthetic_3curtains {' '.join(args.overrides)}; "
             f"{args.draws} augmentation draws per frame", "",
             "| augmentation | " + " | ".join(f"positives at {r} deg" for r in rotations) + " | "
             + " | ".join(f"cars nearest {r} deg" for r in rotations) + " |",
             "|---|" + "---|" * (2 * len(rotations))]
    for name in args.augmentations:
        positives, cars = count(model.anchors, model.assign_cfg, scenes, augmentation(name, overrides), args.draws)
        lines.append(f"| {name} | " + " | ".join(share(positives, i) for i in range(len(rotations))) + " | "
                     + " | ".join(share(cars, i) for i in range(len(rotations))) + " |")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
