"""What several benchmark scripts share: a composed configuration and one split of its dataset, a trained loop, its
command-line arguments, and the split of cars by heading."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from hydra.utils import instantiate

from lc_active.compose import compose_config

def config_and_split(overrides: list[str], split: str, scratch: str):
    """``(cfg, dataset)``: the composed ``conf/train.yaml`` with ``overrides`` (Hydra's run dir ``scratch``) and
    its ``split`` dataset (``"train"``, ``"val"`` or ``"test"``), generated first if it is the synthetic data."""
    cfg = compose_config(overrides, Path(scratch))
    instantiate(cfg.data.prepare)()
    data = instantiate(cfg.data)
    data.setup("fit" if split in ("train", "val") else "test")
    return cfg, data.dataset(split)


def trained_loop(overrides: list[str], ckpt: str, scratch: str):
    """``(cfg, datamodule, detector)`` for the composed ``overrides``: the datamodule set up for the test split
    (its ``loop`` is the configured active-perception loop) and the checkpoint's detector (a path or a shipped
    model's name) in eval mode."""
    import torch

    from lc_active.pretrained import resolve_checkpoint
    from lc_active.train import build

    cfg = compose_config(overrides, Path(scratch))
    datamodule, module, _ = build(cfg)
    datamodule.setup("test")
    module.load_state_dict(torch.load(resolve_checkpoint(ckpt), map_location="cpu", weights_only=False)["state_dict"])
    return cfg, datamodule, module.detector.eval()


ALIGNED_DEG = 22.5
"""A car is aligned with the ego vehicle when its heading lies within this (degrees) of the forward axis or its
reverse, half way to the diagonal; otherwise it is oblique."""


def aligned(yaw, deg: float = ALIGNED_DEG):
    """Whether ego headings ``yaw`` (radians, a tensor of any shape) are aligned (see :data:`ALIGNED_DEG`)."""
    return yaw.sin().abs() < math.sin(math.radians(deg))


def seen_cars(boxes, points, point_cloud_range, min_points: int = 3, margin_m: float = 0.1):
    """The (M', 7) of the ego ``boxes`` (M, 7) whose centre lies in the detector's ``point_cloud_range`` (6 floats) and
    that hold at least ``min_points`` of the (P, 3) ego ``points``, each box grown by ``margin_m`` (m) on every side."""
    import torch

    from lc_active.geometry.boxes import points_in_boxes

    lo, hi = torch.tensor(point_cloud_range[:3]), torch.tensor(point_cloud_range[3:])
    boxes = boxes[((boxes[:, :3] >= lo) & (boxes[:, :3] <= hi)).all(1)]
    return boxes[points_in_boxes(points, boxes, margin_m).sum(0) >= min_points]


def add_trained_loop_arguments(parser: argparse.ArgumentParser, frames: int) -> None:
    """The arguments of a script that runs a checkpoint's loop (:func:`trained_loop`) on the first test frames:
    ``--ckpt``, ``--experiment``, ``--frames`` (default ``frames``) and the Hydra overrides."""
    parser.add_argument("--ckpt", required=True, help="a checkpoint file or a shipped model's name")
    parser.add_argument("--experiment", default="synthetic_3curtains", help="the experiment config the loop is built from")
    parser.add_argument("--frames", type=int, default=frames)
    parser.add_argument("overrides", nargs="*", help="Hydra overrides of the experiment's configuration")
