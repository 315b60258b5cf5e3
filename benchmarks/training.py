"""Seconds per training step with the CPU preset, for K = 0 and K = 3 curtains per sample.

Usage: python benchmarks/training.py [--steps 10] [--batch 2] [--frames 8] [--device cpu|cuda] [--threads N] [--busy N]
Builds the real `synthetic_3curtains` configuration (half-resolution device, `second_cpu` detector, DP planner),
generates a few synthetic frames, and times a training step split into: curtain-generation forwards (detector
in eval mode on the growing cloud), uncertainty maps, planning, curtain simulation (incl. LiDAR), and the
detector's training forward + backward + optimiser step. Prints the share of planning + simulation.
``--busy N`` runs N busy-loop processes beside the measurement (another job sharing the cores), ``--threads``
sets torch's CPU threads (the detector itself always runs on one, see ``SECOND.forward``).
"""

from __future__ import annotations

import argparse
import atexit
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import torch
from hydra.utils import instantiate

from lc_active.compose import compose_config
from lc_active.data.scene import collate_scenes
from lc_active.lit_module import training_targets
from lc_active.train import build


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--steps", type=int, default=10)
    parser.add_argument("--batch", type=int, default=2)
    parser.add_argument("--frames", type=int, default=8)
    parser.add_argument("--device", default="cuda" if torch.cuda.is_available() else "cpu")
    parser.add_argument("--threads", type=int, default=0, help="torch CPU threads (0: the configured default)")
    parser.add_argument("--busy", type=int, default=0, help="busy-loop processes to run beside the measurement")
    args = parser.parse_args()
    tmp = Path(tempfile.mkdtemp())
    cfg = compose_config(["+experiment=synthetic_3curtains", f"data.train_dataset.root={tmp / 'data'}",
                          f"data.prepare.splits.train.frames={args.frames}", "data.prepare.splits.val.frames=1",
                          "data.prepare.splits.test.frames=1"], tmp / "out")
    instantiate(cfg.data.prepare)()
    datamodule, module, _ = build(cfg)
    if args.threads:
        torch.set_num_threads(args.threads)
    busy = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(args.busy)]
    atexit.register(lambda: [p.kill() for p in busy])  # also when the measurement fails
    datamodule.setup("fit")
    dataset = datamodule.scenes.dataset("train")
    detector = module.detector.to(args.device)
    optimizer = torch.optim.AdamW(detector.parameters(), lr=1e-4)
    sync = torch.cuda.synchronize if args.device == "cuda" else (lambda: None)
    print(f"device {args.device}, threads {torch.get_num_threads()}, busy processes {args.busy}, batch {args.batch}, "
          f"image {dataset[0].depth.shape}")
    print(f"{'K':>2} {'step s':>8} {'gen fwd':>8} {'uncert':>8} {'plan':>8} {'sim+lidar':>10} {'train f+b':>10} {'plan+sim %':>11}")
    for k in (0, 3):
        totals = {"detector": 0.0, "uncertainty": 0.0, "planning": 0.0, "curtain": 0.0, "lidar": 0.0, "train": 0.0}
        for step in range(args.steps + 1):
            idx = [(step * args.batch + i) % len(dataset) for i in range(args.batch)]
            scenes = collate_scenes([dataset[i] for i in idx]).to(args.device)
            steps = datamodule.loop.run(detector, scenes.depth, scenes.camera, k, detect_every_step=False)
            sync()
            start = time.perf_counter()
            out = detector(steps[-1].points, args.batch)
            loss = detector.loss(out, training_targets(scenes.boxes, scenes.names, ("Car",)))["loss"]
            optimizer.zero_grad()
            loss.backward()
            optimizer.step()
            sync()
            if step == 0:
                continue  # warm-up
            totals["train"] += time.perf_counter() - start
            for s in steps:
                for stage, t in s.timings.items():
                    totals[stage] += t
        m = {key: v / args.steps for key, v in totals.items()}
        total = sum(m.values())
        share = 100 * (m["planning"] + m["curtain"]) / total
        print(f"{k:>2} {total:>8.3f} {m['detector']:>8.3f} {m['uncertainty']:>8.3f} {m['planning']:>8.3f} "
              f"{m['curtain'] + m['lidar']:>10.3f} {m['train']:>10.3f} {share:>10.1f}%")


if __name__ == "__main__":
    main()
