"""Planner speed at Virtual KITTI size (T = 1242 camera rays, N = 80 nodes per ray).

Prints, measured in one run: graph build time, ms per plan of the DP and the acceleration-limited DP at
batch 1, 8, 32 (with the compiled CPU kernel and with the TorchScript recursion), next to a plain dense
O(T N^2) numpy DP (the original algorithm: N x N transition
matrices per ray pair, float-equality tie-break) as the yardstick; on CUDA also plans per second at
batch 1, 32, 256. Planning time includes sampling the utility map at the nodes.

    python benchmarks/planner.py [--device cpu|cuda] [--threads 1] [--repeats 3]
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np
import torch

from lc_active.geometry.bev import BevGrid
from lc_active.geometry.camera import PinholeCamera
from lc_active.planning import native
from lc_active.planning.dp import AccelDPPlanner, DPPlanner
from lc_active.planning.graph import ConstraintGraph
from lc_active.sensors.device import LightCurtainDevice

GRID = BevGrid(-40.0, 0.0, 80 / 199, 70.4 / 175, 200, 176)  # the original's 0.402 m anchor grid


def dense_numpy_dp(utilities: np.ndarray, graph: ConstraintGraph) -> tuple[np.ndarray, float]:
    """The original dense DP on one map: utilities (L, N) of the reachable rays -> (nodes (L,), objective)."""
    theta = graph.theta.numpy()
    fov = graph.in_fov.numpy()
    L, N = theta.shape
    u = np.where(fov, utilities, -np.inf)
    value, smooth = u[-1].copy(), np.zeros(N)
    arg = np.zeros((L - 1, N), dtype=np.int64)
    dmax = graph.delta_theta_max
    for t in range(L - 2, -1, -1):
        dth2 = (theta[t + 1][None, :] - theta[t][:, None]) ** 2  # (N, N)
        allowed = (dth2 <= dmax**2) & fov[t][:, None] & fov[t + 1][None, :]
        cand = np.where(allowed, value[None, :], -np.inf)
        best = cand.max(1)
        sec = np.where(cand == best[:, None], dth2 + smooth[None, :], np.inf)
        arg[t] = sec.argmin(1)
        smooth = sec[np.arange(N), arg[t]]
        value = u[t] + best
    nodes = np.empty(L, dtype=np.int64)
    nodes[0] = int(np.argmax(value))
    for t in range(L - 1):
        nodes[t + 1] = arg[t, nodes[t]]
    return nodes, float(value[nodes[0]])


def timed(fn, repeats: int, sync) -> float:
    """Best-of-``repeats`` wall time (s) of fn() after one warm-up call."""
    fn()
    sync()
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        sync()
        best = min(best, time.perf_counter() - start)
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--device", default="cuda" if torch.cuda.is_available() else "cpu")
    parser.add_argument("--threads", type=int, default=1, help="torch intra-op threads (CPU)")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    dev = torch.device(args.device)
    sync = (lambda: torch.cuda.synchronize(dev)) if dev.type == "cuda" else (lambda: None)
    sensor = LightCurtainDevice(PinholeCamera.from_hfov(1242, 375, 81.16352842604304), max_angular_acceleration_deg_s2=5e7)
    dp, accel = DPPlanner(sensor), AccelDPPlanner(sensor)
    print(f"device {dev}, torch {torch.__version__}, threads {torch.get_num_threads()}; T = 1242, N = 80")

    build = timed(lambda: ConstraintGraph.build(sensor, dp.ranges, dev), args.repeats, sync)
    pairs = timed(lambda: accel._build_pairs(dp.graph(dev).block()), args.repeats, sync)
    g = dp.block(dev)
    print(f"graph build {build * 1e3:.1f} ms (target < 100 ms); window W = {g.width}; "
          f"acceleration pair graph +{pairs * 1e3:.1f} ms ({accel.pair_graph(dev)[0].src.shape[1]} states per ray)")

    gen = torch.Generator().manual_seed(0)
    maps = torch.rand(256 if dev.type == "cuda" else 32, GRID.nx, GRID.nz, generator=gen).to(dev)

    cpu_block = dp.block("cpu")
    u0 = dp.utilities(maps[:1].cpu(), GRID)[0, dp.graph().ray_lo :].double().numpy()
    dense = timed(lambda: dense_numpy_dp(u0, cpu_block), 1, lambda: None)
    nodes_np, obj_np = dense_numpy_dp(u0, cpu_block)
    plan = dp.plan(maps[:1], GRID)
    print(f"dense numpy DP (yardstick): {dense * 1e3:.1f} ms/plan; objective {obj_np:.4f} vs DPPlanner "
          f"{float(plan.objective[0]):.4f}")

    targets = {("dp", 1): 8.5, ("dp", 32): 0.5, ("accel", 32): 1.7}
    batches = (1, 32, 256) if dev.type == "cuda" else (1, 8, 32)
    # on CPU: the compiled kernel (planning.native, the default) and the TorchScript recursion it replaces
    backends = ("native", "torch") if dev.type == "cpu" and native.kernel() is not None else ("torch",)
    for backend in backends:
        os.environ["LC_ACTIVE_NATIVE"] = "1" if backend == "native" else "0"
        for name, planner in (("dp", dp), ("accel", accel)):
            for b in batches:
                t = timed(lambda: planner.plan(maps[:b], GRID), args.repeats, sync)
                target = targets.get((name, b)) if dev.type == "cpu" and backend == "native" else None
                note = f"  (target <= {target} ms/plan)" if target else ""
                print(f"{name:5s} {backend:6s} batch {b:3d}: {t / b * 1e3:8.2f} ms/plan  {b / t:9.1f} plans/s  "
                      f"{dense / (t / b):6.1f}x the dense numpy DP{note}")
    os.environ.pop("LC_ACTIVE_NATIVE")


if __name__ == "__main__":
    main()
