"""Sensor demo: single-beam LiDAR and one light curtain on an analytic street scene.

Usage: python -m lc_active.demo [--out sensor_demo.png] [--depth 15]
Writes a bird's-eye view (camera FOV, laser, single-beam points, curtain profile, curtain returns)
and a side view (depth vs height) of the same returns.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib.pyplot as plt
import torch

from lc_active.geometry.camera import PinholeCamera
from lc_active.sensors.curtain import CurtainSimulator
from lc_active.sensors.device import LightCurtainDevice
from lc_active.sensors.lidar import single_beam_lidar
from lc_active.sensors.analytic_scene import box_street_depth
from lc_active.viz import bev


def main(argv: list[str] | None = None) -> Path:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, default=Path("sensor_demo.png"))
    parser.add_argument("--depth", type=float, default=20.0, help="depth of the frontoparallel curtain (m)")
    args = parser.parse_args(argv)

    device = LightCurtainDevice(PinholeCamera.from_hfov(1242, 375, 81.16352842604304))
    depth = box_street_depth(device.camera).unsqueeze(0)
    lidar = single_beam_lidar()(depth, device.camera)
    d = device.ray_directions(dtype=torch.float64)
    # a curtain that is frontoparallel at the requested depth, with a bump forward on the right
    ranges = args.depth / d[:, 1] + 12.0 * torch.exp(-((torch.arange(device.num_rays) - 0.7 * device.num_rays) / 60.0) ** 2)
    profile = device.profile_from_ranges(ranges).unsqueeze(0)
    returns = CurtainSimulator(device)(depth, profile)
    feas = device.check_profile(profile)

    fig, (ax, side) = plt.subplots(1, 2, figsize=(12, 5.5), gridspec_kw={"width_ratios": [1, 1.2]})
    bev.new_bev_axes(ax, (-30, 30), (0, 62), f"bird's-eye view: {returns.points.shape[0]} curtain returns, "
                     f"{int(returns.deviated.sum())} rays clamped by the galvo")
    bev.draw_fov(ax, device)
    bev.draw_profile(ax, profile[0], label="requested curtain", color="tab:green")
    bev.draw_profile(ax, returns.executed_profile[0], label="executed curtain", color="tab:olive", lw=0.8)
    bev.draw_points(ax, returns.points[:, 1:], by_intensity=True, size=4.0)
    bev.draw_points(ax, lidar[:, 1:], color="tab:blue", label="single-beam LiDAR", size=6)
    ax.legend(loc="upper left", fontsize=7)
    side.scatter(returns.points[:, 3], -returns.points[:, 2], s=0.5, c=returns.points[:, 4], cmap="autumn")
    side.scatter(lidar[:, 3], -lidar[:, 2], s=6, color="tab:blue")
    side.axhline(-1.65, color="0.5", lw=0.8, ls="--")
    side.set_xlabel("camera z (m, forward)")
    side.set_ylabel("height above camera (m)")
    side.set_title(f"side view (ground at -1.65 m); profile feasible: {bool(feas.feasible[0])}", fontsize=9)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    bev.save(fig, args.out)
    print(f"wrote {args.out}")
    return args.out


if __name__ == "__main__":
    main()
