"""Time of the KITTI-protocol evaluation for a test set evaluated after each of 10 curtain steps.

Usage: python benchmarks/evaluation.py [--frames 1165] [--steps 10] [--dets 20] [--seed 0]
Builds synthetic frames (4-12 GT cars/vans per frame, projected with KITTI-like intrinsics) and, per
curtain step, about ``--dets`` detections per frame (jittered GT boxes that tighten with the step, plus
clutter), converted with ``detections_to_kitti_annos``. Prints the seconds for the conversion and for
``evaluate`` over all steps (wall clock, the target is under 10 s for the defaults, and CPU time, which
shared machines disturb less) and the moderate AP11 per step.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import torch

from lc_active.evaluation.kitti import detections_to_kitti_annos, evaluate, format_table, gt_to_kitti_anno
from lc_active.geometry.camera import PinholeCamera


def synthetic_frames(n_frames: int, rng: np.random.Generator) -> list[torch.Tensor]:
    """Per frame, GT ego boxes (G, 7) of cars 4-12 per frame, in front of the camera."""
    frames = []
    for _ in range(n_frames):
        g = int(rng.integers(4, 13))
        b = np.zeros((g, 7))
        b[:, 0] = rng.uniform(4, 60, g)
        b[:, 1] = rng.uniform(-0.6, 0.6, g) * b[:, 0]  # mostly inside the ~81 degree field of view
        b[:, 3:6] = np.c_[rng.uniform(3.5, 4.5, g), rng.uniform(1.5, 1.9, g), rng.uniform(1.4, 1.7, g)]
        b[:, 2] = -1.65 + b[:, 5] / 2  # on a ground plane 1.65 m below the camera
        b[:, 6] = rng.uniform(-np.pi, np.pi, g)
        frames.append(torch.from_numpy(b))
    return frames


def detections(gt: torch.Tensor, n_dets: int, step: int, rng: np.random.Generator):
    """Jittered copies of the GT (noise shrinking with the curtain step) plus clutter; (D, 7), (D,)."""
    g = gt.shape[0]
    noise = 0.4 / (1 + step)
    det = gt.numpy() + np.c_[rng.normal(0, noise, (g, 3)), rng.normal(0, noise / 4, (g, 3)), rng.normal(0, noise, g)]
    det[:, 3:6] = np.abs(det[:, 3:6])
    clutter = synthetic_frames(1, rng)[0].numpy()
    n_clutter = max(0, n_dets - g)
    clutter = np.resize(clutter, (n_clutter, 7)) + rng.normal(0, 1.0, (n_clutter, 7)) * [1, 1, 0, 0, 0, 0, 1]
    scores = np.r_[rng.uniform(0.4, 1.0, g), rng.uniform(0.05, 0.7, n_clutter)]
    return torch.from_numpy(np.r_[det, clutter]).float(), torch.from_numpy(scores).float()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--frames", type=int, default=1165)
    parser.add_argument("--steps", type=int, default=10)
    parser.add_argument("--dets", type=int, default=20)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    torch.set_num_threads(1)
    rng = np.random.default_rng(args.seed)
    camera = PinholeCamera(1242, 375, 721.5377, 721.5377, 609.5593, 172.854)
    gt_boxes = synthetic_frames(args.frames, rng)
    gt_annos = []
    for b in gt_boxes:
        names = np.where(rng.uniform(size=len(b)) < 0.1, "Van", "Car")
        gt_annos.append(gt_to_kitti_anno(b, names, occluded=rng.integers(0, 3, len(b)),
                                         truncated=rng.choice([0.0, 0.2, 0.4], len(b)), camera=camera))
    raw = [[detections(b, args.dets, k, rng) for b in gt_boxes] for k in range(args.steps)]
    n_dets = sum(len(s) for step in raw for _, s in step)

    start = time.perf_counter()
    dt_steps = [detections_to_kitti_annos([d for d, _ in step], [s for _, s in step], camera) for step in raw]
    t_convert = time.perf_counter() - start
    start, cpu_start = time.perf_counter(), time.process_time()
    results = {f"step {k}": evaluate(gt_annos, dt) for k, dt in enumerate(dt_steps)}
    t_eval, cpu_eval = time.perf_counter() - start, time.process_time() - cpu_start

    print(f"{args.frames} frames x {args.steps} steps, {n_dets / (args.frames * args.steps):.1f} detections and "
          f"{sum(len(b) for b in gt_boxes) / args.frames:.1f} GT boxes per frame, 1 torch thread")
    print(f"convert (detections_to_kitti_annos): {t_convert:6.2f} s")
    per_step = t_eval / args.steps
    print(f"evaluate (all {args.steps} steps):      {t_eval:6.2f} s  ({per_step:.2f} s per step; target < 10 s), "
          f"CPU time {cpu_eval:.2f} s")
    print(format_table(results))


if __name__ == "__main__":
    main()
