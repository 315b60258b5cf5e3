"""Synthetic-scene generation speed and reader throughput on this machine.

Prints frames generated per second (ray casting + labels, and including PNG/label writing) at
1242x375 and at the default half resolution, then reader throughput (VKITTI 1.3.1 layout, the
synthetic frames just written) for direct indexing and for a DataLoader with workers.

    python benchmarks/data.py [--frames 20] [--workers 2]
"""

from __future__ import annotations

import argparse
import tempfile
import time

import torch
from torch.utils.data import DataLoader

from lc_active.data.scene import collate_scenes
from lc_active.data.synthetic import GeneratorConfig, generate_dataset, generate_frame
from lc_active.data.vkitti import VKittiDataset


def rate(n: int, seconds: float, cpu: float | None = None) -> str:
    """Wall-clock frames/s and ms/frame, plus this process's CPU ms/frame (robust to other load) if given."""
    out = f"{n / seconds:7.2f} frames/s ({1000 * seconds / n:7.1f} ms/frame"
    return out + (f", CPU {1000 * cpu / n:6.1f} ms/frame)" if cpu is not None else ")")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--frames", type=int, default=20)
    p.add_argument("--workers", type=int, default=2)
    a = p.parse_args()
    torch.set_num_threads(1)
    print(f"torch {torch.__version__}, 1 intra-op thread, {a.frames} frames per measurement")
    for scale in (1.0, 0.5):
        cfg = GeneratorConfig(scale=scale)
        cam = cfg.camera()
        generate_frame(cfg, 99, 0)  # warm-up
        t, c = time.perf_counter(), time.process_time()
        for i in range(a.frames):
            generate_frame(cfg, 99, i)
        render, render_cpu = time.perf_counter() - t, time.process_time() - c
        with tempfile.TemporaryDirectory() as root:
            t, c = time.perf_counter(), time.process_time()
            generate_dataset(root, a.frames, 99, cfg, world="bench", progress=False)
            written, written_cpu = time.perf_counter() - t, time.process_time() - c
            ds = VKittiDataset(root, ["bench"], ["clone"], scale=scale)
            t, c = time.perf_counter(), time.process_time()
            for i in range(len(ds)):
                ds[i]
            read, read_cpu = time.perf_counter() - t, time.process_time() - c
            loader = DataLoader(ds, batch_size=2, num_workers=a.workers, collate_fn=collate_scenes)
            t = time.perf_counter()
            n = sum(len(b) for b in loader)
            loaded = time.perf_counter() - t
        print(f"{cam.width}x{cam.height}:")
        print(f"  generate (render + labels)       {rate(a.frames, render, render_cpu)}")
        print(f"  generate + write VKITTI files     {rate(a.frames, written, written_cpu)}")
        print(f"  read, direct indexing             {rate(len(ds), read, read_cpu)}")
        print(f"  read, DataLoader {a.workers} workers, batch 2 {rate(n, loaded)} (incl. worker start-up)")


if __name__ == "__main__":
    main()
