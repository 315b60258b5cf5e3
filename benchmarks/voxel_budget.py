"""Do curtain returns reach the detector? What voxelisation keeps of them and what it mixes them with.

    python benchmarks/voxel_budget.py --ckpt CKPT_OR_SHIPPED_NAME [--planner oracle] [--frames 40] [overrides ...]

For the first test frames, runs the loop with the checkpoint's detector for 3 curtains of ``--planner`` and
passes each cloud (after 0..3 curtains) through the detector's own ``Voxelizer`` in training mode (the
training cap, shuffled) and in evaluation mode, with the feature column replaced by the point's source
(LiDAR, curtain return off / on a GT car) so that what is kept can be attributed. Prints per step: points
per frame (LiDAR / curtain returns), returns outside the detector's range (dropped before voxelisation),
voxels per frame against the cap, the share of curtain returns dropped by the voxel cap and by the
points-per-voxel cap, the share of curtain-return voxels that also hold LiDAR points (where the voxel mean
dilutes the returns' feature), and the share of the returns on GT cars that the detector receives. These
are the "how returns enter the detector" candidate causes of the regime study.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import torch

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import trained_loop  # noqa: E402

from lc_active.data.scene import collate_scenes  # noqa: E402
from lc_active.geometry.boxes import points_in_boxes  # noqa: E402
from lc_active.planning.factory import make_planner  # noqa: E402


def tagged(cloud: torch.Tensor, num_lidar: int, scenes) -> torch.Tensor:
    """``cloud`` (P, 5) ego with its feature column replaced by the point's source: 0 = LiDAR (the first
    ``num_lidar`` rows), 1 = curtain return off any GT car, 2 = curtain return inside a GT Car box grown by 0.3 m."""
    cloud = cloud.clone()
    cloud[:num_lidar, 4] = 0.0
    cloud[num_lidar:, 4] = 1.0
    for b in range(len(scenes)):
        car = torch.tensor([name == "Car" for name in scenes.names[b]], dtype=torch.bool)
        rows = (cloud[:, 0] == b).nonzero(as_tuple=True)[0]
        rows = rows[rows >= num_lidar]
        if car.any() and rows.numel():
            on = points_in_boxes(cloud[rows, 1:4].double(), scenes.boxes[b][car].double(), 0.3).any(1)
            cloud[rows[on], 4] = 2.0
    return cloud


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--ckpt", required=True)
    parser.add_argument("--planner", default="oracle")
    parser.add_argument("--frames", type=int, default=40)
    parser.add_argument("overrides", nargs="*", default=["+experiment=synthetic_3curtains"])
    args = parser.parse_args()
    torch.set_num_threads(1)
    torch.manual_seed(0)
    cfg, datamodule, detector = trained_loop([*args.overrides, f"planner={args.planner}"], args.ckpt, "/tmp/voxel_budget")
    voxelizer = detector.voxelizer
    lo = torch.tensor(voxelizer.point_cloud_range[:3])
    hi = torch.tensor(voxelizer.point_cloud_range[3:])
    dataset = datamodule.scenes.dataset("test")
    planner = make_planner(cfg.planner, datamodule.loop.device_model)
    n = min(args.frames, len(dataset))
    keys = ("lidar", "returns", "out_of_range", "voxels_train", "voxels_eval", "max_voxels", "cap_drop_train",
            "cap_drop_eval", "ppv_drop", "ret_voxels", "mixed_voxels", "on_car", "on_car_kept")
    rows = [dict.fromkeys(keys, 0.0) for _ in range(4)]
    for start in range(0, n, 4):
        scenes = collate_scenes([dataset[i] for i in range(start, min(start + 4, n))])
        batch = len(scenes)
        steps = datamodule.loop.run(detector, scenes.depth, scenes.camera, 3, planner=planner,
                                    generator=torch.Generator().manual_seed(0), scenes=scenes, detect_every_step=False)
        for k in range(4):
            cloud, r = tagged(steps[k].points, steps[0].points.shape[0], scenes), rows[k]
            is_ret = cloud[:, 4] > 0
            r["on_car"] += int((cloud[:, 4] == 2).sum())
            inside = ((cloud[:, 1:4] >= lo) & (cloud[:, 1:4] < hi)).all(1)
            r["lidar"] += int((~is_ret).sum())
            r["returns"] += int(is_ret.sum())
            r["out_of_range"] += int((is_ret & ~inside).sum())
            for mode in ("train", "eval"):
                voxelizer.train(mode == "train")
                vox = voxelizer(cloud, batch)
                r[f"voxels_{mode}"] += int(vox["voxels_per_sample"].sum())
                src = vox["point_xyzf"][:, 3]
                if mode == "eval":
                    r["on_car_kept"] += int((src == 2).sum())
                    # without caps: how many in-range returns the caps remove, split by which cap
                    uncapped = type(voxelizer)(voxelizer.point_cloud_range, voxelizer.voxel_size, 10 ** 6, 10 ** 8, 10 ** 8, False)
                    free = uncapped(cloud, batch)
                    r["max_voxels"] = max(r["max_voxels"], int(free["voxels_per_sample"].max()))
                    ppv = type(voxelizer)(voxelizer.point_cloud_range, voxelizer.voxel_size,
                                          voxelizer.max_points_per_voxel, 10 ** 8, 10 ** 8, False)(cloud, batch)
                    r["ppv_drop"] += int((free["point_xyzf"][:, 3] > 0).sum() - (ppv["point_xyzf"][:, 3] > 0).sum())
                    has_ret = torch.zeros(free["voxel_coords"].shape[0], dtype=torch.bool)
                    has_lidar = torch.zeros_like(has_ret)
                    has_ret[free["point_voxel"][free["point_xyzf"][:, 3] > 0]] = True
                    has_lidar[free["point_voxel"][free["point_xyzf"][:, 3] == 0]] = True
                    r["ret_voxels"] += int(has_ret.sum())
                    r["mixed_voxels"] += int((has_ret & has_lidar).sum())
                    r["cap_drop_eval"] += int((is_ret & inside).sum()) - int((src > 0).sum())
                else:
                    r["cap_drop_train"] += int((is_ret & inside).sum()) - int((src > 0).sum())
    voxelizer.eval()
    print(f"{n} test frames, detector {args.ckpt}, curtains by {args.planner}; caps: {voxelizer.max_voxels_train} voxels "
          f"(train) / {voxelizer.max_voxels_eval} (eval) per frame, {voxelizer.max_points_per_voxel} points per voxel")
    print(f"{'curtains':>8}{'LiDAR pts':>10}{'returns':>9}{'out of range':>13}{'voxels tr/ev':>14}{'max voxels':>11}"
          f"{'returns dropped: train':>23}{'eval':>7}{'of which >5/voxel':>18}{'return voxels with LiDAR':>26}")
    for k, r in enumerate(rows):
        ret = max(r["returns"], 1)
        print(f"{k:>8}{r['lidar'] / n:>10.0f}{r['returns'] / n:>9.0f}{r['out_of_range'] / ret:>13.1%}"
              f"{r['voxels_train'] / n:>7.0f}/{r['voxels_eval'] / n:<6.0f}{r['max_voxels']:>11.0f}"
              f"{r['cap_drop_train'] / ret:>23.1%}{r['cap_drop_eval'] / ret:>7.1%}{r['ppv_drop'] / ret:>18.1%}"
              f"{r['mixed_voxels'] / max(r['ret_voxels'], 1):>26.1%}{r['on_car'] / ret:>16.1%}"
              f"{r['on_car_kept'] / max(r['on_car'], 1):>13.1%}")


if __name__ == "__main__":
    main()
