"""Fit Platt scaling of a detector's per-anchor probabilities on the validation split (``lc_active.calibration``).

    python benchmarks/calibration.py --ckpt CKPT_OR_SHIPPED_NAME [--frames 100] [--curtains 3] [overrides ...]
    python benchmarks/calibration.py --ckpt CKPT --split test --apply SCALE BIAS   # check a fit on other frames
    python benchmarks/calibration.py --ckpt CKPT --write fit.json   # also write {"scale": S, "bias": B} (benchmarks/reproduce.py)

For the first ``--frames`` frames of ``--split`` (default ``val``; never fit on the test split) of the configured
data (default: the synthetic main job), runs the loop with the checkpoint's detector and the configured planner
for ``--curtains`` curtains, collects every anchor's logit on the cloud after each of 0..K curtains with its
training label (positives matched to a GT car, negatives; ignored anchors dropped; anchors in the camera's field of
view only), fits ``p = sigmoid(scale * logit + bias)`` (or takes ``--apply``'s values) and prints the scale and
bias, the mean BCE before and after, and the reliability table (mean predicted p against the observed positive
rate per probability bin) before and after. The printed ``calibration: {...}`` line goes into a config.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import torch
from hydra.utils import instantiate

from lc_active.calibration import bce, collect_anchor_logits, fit_platt, reliability
from lc_active.compose import compose_config
from lc_active.pretrained import resolve_checkpoint
from lc_active.train import build
from lc_active.uncertainty import binary_entropy_bits

EDGES = (0.0, 0.001, 0.003, 0.01, 0.02, 0.05, 0.1, 0.2, 0.3, 0.5, 0.7, 0.9, 1.0)


def print_reliability(title: str, probs: torch.Tensor, labels: torch.Tensor) -> None:
    print(f"reliability {title}:")
    print(f"  {'p bin':<14}{'anchors':>10}{'mean p':>10}{'observed':>10}")
    for lo, hi, n, mean_p, rate in reliability(probs, labels, EDGES):
        if n:
            print(f"  [{lo:.3f}, {hi:.3f}){n:>10}{mean_p:>10.4f}{rate:>10.4f}")
    ece = sum(n * abs(m - r) for _, _, n, m, r in reliability(probs, labels, EDGES) if n) / len(probs)
    print(f"  expected calibration error {ece:.5f}; mean p {float(probs.mean()):.5f}, positive rate {float(labels.double().mean()):.5f}")
    h = binary_entropy_bits(probs[labels == 0].double())
    h = h[:: len(h) // 2**24 + 1]  # torch.quantile takes at most 2**24 values
    print(f"  entropy of negative anchors (bits): 5th percentile {float(h.quantile(0.05)):.4f}, median {float(h.median()):.4f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--ckpt", required=True)
    parser.add_argument("--frames", type=int, default=100)
    parser.add_argument("--curtains", type=int, default=3, help="collect after each of 0..K curtains")
    parser.add_argument("--split", default="val", choices=("train", "val", "test"))
    parser.add_argument("--apply", nargs=2, type=float, metavar=("SCALE", "BIAS"), help="evaluate these values instead of fitting")
    parser.add_argument("--write", type=Path, help="write the scale and bias (rounded as printed) to this JSON file")
    parser.add_argument("overrides", nargs="*", default=["+experiment=synthetic_3curtains"])
    args = parser.parse_args()
    torch.set_num_threads(1)
    cfg = compose_config(args.overrides, Path("/tmp/calibration"))
    instantiate(cfg.data.prepare)()
    datamodule, module, _ = build(cfg)
    datamodule.setup("fit" if args.split in ("train", "val") else "test")
    module.load_state_dict(torch.load(resolve_checkpoint(args.ckpt), map_location="cpu", weights_only=False)["state_dict"])
    dataset = datamodule.scenes.dataset(args.split)
    n = min(args.frames, len(dataset))
    logits, labels = collect_anchor_logits(datamodule.loop, module.detector, dataset, n, args.curtains, module.classes)
    print(f"{n} {args.split} frames x {args.curtains + 1} clouds (0..{args.curtains} curtains, planner {cfg.planner_name}), "
          f"detector {args.ckpt}: {len(labels)} anchors in view (ignored dropped), {int(labels.sum())} positive")
    if args.apply:
        scale, bias = args.apply
        print(f"applied: scale = {scale:.4f}, bias = {bias:.4f}")
    else:
        scale, bias = fit_platt(logits, labels)
        print(f"fitted: scale = {scale:.4f}, bias = {bias:.4f}")
        print(f"calibration: {{scale: {scale:.4f}, bias: {bias:.4f}}}")
    if args.write:
        args.write.write_text(json.dumps({"scale": round(scale, 4), "bias": round(bias, 4)}) + "\n")
    print(f"mean BCE (nats): raw {bce(logits, labels):.5f}, calibrated {bce(logits, labels, scale, bias):.5f}")
    raw, cal = torch.sigmoid(logits.double()), torch.sigmoid(scale * logits.double() + bias)
    print_reliability("raw sigmoid(logit)", raw, labels)
    print_reliability("calibrated sigmoid(scale*logit + bias)", cal, labels)
    rate = torch.tensor(float(labels.double().mean()), dtype=torch.float64)
    print(f"positive rate of these anchors {float(rate):.5f}, its entropy {float(binary_entropy_bits(rate)):.4f} bits")


if __name__ == "__main__":
    main()
