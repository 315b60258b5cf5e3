"""Curtain simulation time versus the device's own sweep time (T * Delta t = 1242 * 15 us = 18.6 ms).

Usage: python benchmarks/sensors.py [--device cpu|cuda] [--repeats 10]
Prints, per scene and batch size, the time to simulate one curtain and its ratio to the sweep time.
"""

from __future__ import annotations

import argparse
import time

import torch

from lc_active.geometry.camera import PinholeCamera
from lc_active.sensors.curtain import CurtainSimulator
from lc_active.sensors.device import LightCurtainDevice
from lc_active.sensors.lidar import single_beam_lidar
from lc_active.sensors.analytic_scene import box_street_depth


def timed(fn, repeats: int, device: str) -> float:
    fn()
    if device == "cuda":
        torch.cuda.synchronize()
    start = time.perf_counter()
    for _ in range(repeats):
        fn()
    if device == "cuda":
        torch.cuda.synchronize()
    return (time.perf_counter() - start) / repeats


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--device", default="cuda" if torch.cuda.is_available() else "cpu")
    parser.add_argument("--repeats", type=int, default=10)
    args = parser.parse_args()
    camera = PinholeCamera.from_hfov(1242, 375, 81.16352842604304)
    device = LightCurtainDevice(camera)
    sim = CurtainSimulator(device)
    street = box_street_depth(camera).float().to(args.device)
    wall = torch.full_like(street, 15.0)
    d = device.ray_directions(args.device)
    profile = device.profile_from_ranges(15.0 / d[:, 1])  # frontoparallel at 15 m
    print(f"device {args.device}, threads {torch.get_num_threads()}, sweep time {device.sweep_time_s * 1e3:.1f} ms")
    print(f"{'scene':<22}{'batch':>6}{'returns/curtain':>17}{'ms/curtain':>12}{'ratio':>8}")
    for name, depth in (("street (ground+boxes)", street), ("wall at 15 m (worst)", wall)):
        for batch in (1, 8):
            dep = depth.expand(batch, -1, -1).contiguous()
            prof = profile.expand(batch, -1, -1).contiguous()
            n = sim(dep, prof).points.shape[0] / batch
            t = timed(lambda: sim(dep, prof), args.repeats, args.device) / batch
            print(f"{name:<22}{batch:>6}{n:>17.0f}{t * 1e3:>12.2f}{t / device.sweep_time_s:>8.2f}")
    lidar = single_beam_lidar()
    for batch in (1, 8):
        dep = street.expand(batch, -1, -1).contiguous()
        t = timed(lambda: lidar(dep, camera), args.repeats, args.device) / batch
        print(f"single-beam LiDAR, batch {batch}: {t * 1e3:.2f} ms/frame")


if __name__ == "__main__":
    main()
