"""Benchmark SECOND presets on this machine: forward and forward+backward time per sample, voxels per sample,
peak memory (per batch), for single-beam-only (~200 points) and 3-curtain (~20k points) clouds.

    python benchmarks/detector.py [--batch 2] [--repeats 3] [--threads N] [--presets second second_cpu]

Each (preset, cloud) runs in its own subprocess so that peak memory is that run's own: on CPU it is the peak
resident set size during the timed passes minus the resident size after building the model and the cloud
(``ru_maxrss``, measured before the warm-up pass); on CUDA it is ``torch.cuda.max_memory_allocated``. Times are medians over ``--repeats``
after one warm-up pass; "forward" is an eval-mode, no-grad pass (inference and online curtain generation),
"fwd+bwd" is a train-mode forward + loss + backward (one training step without the optimiser). Voxels per
sample are given for eval and train mode (the presets cap them at 40000 / 17000 per sample).
Clouds are synthetic, in the ego frame and inside each preset's range (80 degree field of view):
* single beam: 200 returns on a horizontal band 0.3 m below the camera, ranges 4 m .. 0.9 x_max;
* 3 curtains: the single beam plus 3 wavy curtain surfaces with points from the ground (-1.8 m) to +0.7 m,
  ~20k points in total (the paper keeps curtain returns up to 2 m above the camera);
* ``3curtains_3k`` (optional): the same with ~3k points, the CPU training regime.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

import torch

CONF = Path(__file__).resolve().parents[1] / "conf"


def make_cloud(kind: str, batch: int, x_max: float, y_max: float, seed: int = 0) -> torch.Tensor:
    """(P, 5) ``(b, x, y, z, feature)`` ego-frame cloud for ``batch`` samples (see module docstring)."""
    g = torch.Generator().manual_seed(seed)
    half_fov = math.radians(40.0)
    out = []
    for b in range(batch):
        parts = []
        ang = (2 * torch.rand(200, generator=g) - 1) * half_fov
        r = 4 + torch.rand(200, generator=g) * (0.9 * x_max - 4)
        parts.append(torch.stack([r * torch.cos(ang), r * torch.sin(ang), torch.full((200,), -0.3), torch.ones(200)], 1))
        if kind.startswith("3curtains"):
            per = ((3000 if kind == "3curtains_3k" else 20000) - 200) // 3
            for c in range(3):
                u = torch.rand(per, generator=g)
                a = (2 * u - 1) * half_fov
                depth = (0.2 + 0.2 * c) * x_max + 0.05 * x_max * torch.sin(8 * u + c)
                z = -1.8 + torch.rand(per, generator=g) * 2.5
                parts.append(torch.stack([depth * torch.cos(a), depth * torch.sin(a), z, 0.2 + 0.8 * torch.rand(per, generator=g)], 1))
        p = torch.cat(parts)
        p = p[p[:, 1].abs() < y_max]
        out.append(torch.cat([torch.full((p.shape[0], 1), float(b)), p], 1))
    return torch.cat(out)


def _rss_bytes() -> int:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def run_one(preset: str, kind: str, batch: int, repeats: int, device: str) -> dict:
    import warnings

    warnings.filterwarnings("ignore")
    from hydra import compose, initialize_config_dir
    from hydra.utils import instantiate

    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        model = instantiate(compose(overrides=[f"+model={preset}"]).model).to(device)
    rng = model.point_cloud_range
    pts = make_cloud(kind, batch, rng[3], min(abs(rng[1]), rng[4])).to(device)
    gt = [torch.tensor([[0.5 * rng[3], 0.0, -1.0, 3.9, 1.6, 1.56, 0.3]], device=device)] * batch
    sync = torch.cuda.synchronize if device.startswith("cuda") else (lambda: None)

    def fwd():
        model.eval()
        with torch.no_grad():
            return model(pts, batch)

    def step():
        model.train()
        model.zero_grad(set_to_none=True)
        out = model(pts, batch)
        model.loss(out, gt)["loss"].backward()
        return out

    base = _rss_bytes()
    fwd(), step()  # warm-up (allocations, spconv tuning)
    if device.startswith("cuda"):
        torch.cuda.reset_peak_memory_stats()
    times, vox = {}, {}
    for name, fn in (("forward", fwd), ("fwd+bwd", step)):
        ts = []
        for _ in range(repeats):
            sync()
            t = time.perf_counter()
            out = fn()
            sync()
            ts.append(time.perf_counter() - t)
        times[name] = statistics.median(ts) / batch
        vox[name] = out["num_voxels"].float().mean().item()
    peak = (torch.cuda.max_memory_allocated() if device.startswith("cuda")
            else resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024 - base)
    return dict(preset=preset, cloud=kind, points_per_sample=pts.shape[0] / batch, voxels_eval=vox["forward"], voxels_train=vox["fwd+bwd"],
                forward_s=times["forward"], fwd_bwd_s=times["fwd+bwd"], peak_mem_mib=peak / 2**20,
                bev=list(model.anchors.shape[1:3]), threads=torch.get_num_threads(), device=device)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--presets", nargs="+", default=["second", "second_cpu"])
    ap.add_argument("--clouds", nargs="+", default=["single_beam", "3curtains"])
    ap.add_argument("--batch", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--threads", type=int, default=0, help="torch CPU threads (0: torch's default)")
    ap.add_argument("--device", default="cuda" if torch.cuda.is_available() else "cpu")
    ap.add_argument("--_child", nargs=2, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.threads:
        torch.set_num_threads(args.threads)
    if args._child:
        print(json.dumps(run_one(args._child[0], args._child[1], args.batch, args.repeats, args.device)))
        return
    print(f"# device {args.device}, torch threads {args.threads or torch.get_num_threads()}, batch {args.batch}, "
          f"median of {args.repeats}; load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    head = f"{'preset':<11} {'cloud':<12} {'BEV':>9} {'pts/sample':>10} {'voxels eval/train':>17} {'forward s/sample':>16} {'fwd+bwd s/sample':>16} {'peak MiB':>9}"
    # peak MiB: extra memory of one batch of --batch samples over the built model and cloud (see docstring)
    print(head)
    rows = []
    for preset in args.presets:
        for kind in args.clouds:
            cmd = [sys.executable, __file__, "--_child", preset, kind, "--batch", str(args.batch), "--repeats", str(args.repeats),
                   "--threads", str(args.threads), "--device", args.device]
            res = subprocess.run(cmd, capture_output=True, text=True)
            if res.returncode != 0:
                print(f"{preset:<11} {kind:<12} FAILED: {res.stderr.strip().splitlines()[-1] if res.stderr else res.returncode}")
                continue
            r = json.loads(res.stdout.strip().splitlines()[-1])
            rows.append(r)
            vs = f"{r['voxels_eval']:.0f}/{r['voxels_train']:.0f}"
            print(f"{preset:<11} {kind:<12} {'x'.join(map(str, r['bev'])):>9} {r['points_per_sample']:>10.0f} {vs:>17} "
                  f"{r['forward_s']:>16.3f} {r['fwd_bwd_s']:>16.3f} {r['peak_mem_mib']:>9.0f}")
    by = {(r["preset"], r["cloud"]): r for r in rows}
    for kind in args.clouds:
        a, b = by.get(("second", kind)), by.get(("second_cpu", kind))
        if a and b:
            print(f"# {kind}: second_cpu is {a['forward_s'] / b['forward_s']:.1f}x faster forward, "
                  f"{a['fwd_bwd_s'] / b['fwd_bwd_s']:.1f}x faster fwd+bwd than second")


if __name__ == "__main__":
    main()
