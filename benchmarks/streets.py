"""Streets as they are: what each relief preset does to the world the sensors see (issue: road relief, a tilting rig).

    python benchmarks/streets.py pose     [--frames 2000]              # pose / relief statistics against the sources
    python benchmarks/streets.py coverage [--presets flat vkitti kitti] [--worlds test unseen] [--data v5 v6]
    python benchmarks/streets.py runs     [--presets vkitti kitti flat] [--jobs 2] [--only NAME ...]  # resumable
    python benchmarks/streets.py report                                   # results/streets/tables.md from the runs
    python benchmarks/streets.py factors  [--family v3 v5]                # results/streets/unseen_factors[_v5].md
    python benchmarks/streets.py compare  BASE NEW [--seeds 0 1 2] [--out FILE]  # two model families, test + unseen

``pose`` samples the rig and the road of ``--frames`` street layouts per preset (no rendering) and prints the
body's pitch and roll against gravity (road slope + body attitude; KITTI's OXTS measures these) and the height of a
body-horizontal beam 0.3 m below the camera above the road straight ahead at 20 / 40 / 70 m, less its nominal
1.35 m, as p5 / p50 / p95: the statistics each preset must reproduce (docs/streets.md).

``coverage`` renders each preset's test world (the data config's split, generated on first use) and prints, for the
moderate cars (KITTI: 2D height > 25 px at native resolution, occlusion <= 1, truncation <= 0.3): the share with at
least 3 single-beam points and with at least 3 points of the 64-beam LiDAR, by distance; and the share whose box
leaves the detector's z-range [-3, 1] m (ego frame) or whose centre leaves the post-processing range [-2.2, 0.8] m.
``--data v6`` measures the candidate data version ``LAYOUT_V6`` instead of the default (v5).
Outputs go to ``results/streets/{pose,coverage_<preset>_<world>[_v6]}.txt``.

``runs`` trains, per preset, the DP main job (``dp``), the single-beam-only (``sb``) and the 64-beam-only (``mb64``)
models at the main job's budget (1500 steps), and evaluates the DP model with ground-truth curtains
(``oracle``) after 0..3 curtains, on the training worlds' validation frames (``val_dp``) and, for the default preset, on the unseen world (``unseen_dp``,
``unseen_oracle``), and trains one findability variant (``mix``: half of the training curtains placed from
ground truth, the rest by the DP; tested with DP curtains, ``mix_dp``), the main job with three times its
training budget (``long``), with the visibility-aware utility (``vis``), and with a second seed (``dp_<preset>_s1``).
Later families (issue 21 and 23 follow-ups) are commented where they are planned; ``factor_<factor>_dp3_s<seed>``
evaluates the claims study's five main models at 0 curtains on the test world with one group of the unseen world's
statistics at a time (``UNSEEN_FACTORS``; ``coverage --worlds factor_<factor>`` tabulates those worlds).
Each run's folder is ``results/streets/runs/<name>_<preset>``; a run whose
``sweep_test.csv`` exists is skipped, so an interrupted study resumes. ``report`` tabulates them.
"""

from __future__ import annotations

import argparse
import csv
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import torch
from hydra.utils import instantiate
from omegaconf import OmegaConf

sys.path.insert(0, str(Path(__file__).resolve().parent))
from claims_plan import BASELINES  # noqa: E402
from claims_stats import paired, read_sweep, seed_family, t_interval, welch, world_rows  # noqa: E402
from common import compose_config  # noqa: E402

from lc_active.data.relief import beam_height_above_road  # noqa: E402
from lc_active.data.synthetic import GeneratorConfig, _layout, _relief_and_rig, world_generator  # noqa: E402
from lc_active.geometry.boxes import points_in_boxes  # noqa: E402
from lc_active.geometry.frames import cam_to_ego  # noqa: E402
from lc_active.sensors.lidar import multi_beam_lidar, single_beam_lidar  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "results" / "streets"
RUNS = OUT / "runs"
PRESETS = ("flat", "vkitti", "kitti")
DISTANCE_BINS = (0, 20, 30, 40, 50, 70.4)
#: KITTI's statistics the presets stand for (docs/streets.md): beam height above the road less nominal, p5 / p95 (m)
KITTI_BEAM = {20: (-0.2, 0.2), 40: (-0.55, 0.55), 70: (-1.2, 1.3)}
#: the unseen world's changes against the held-out test world, one world each (conf/experiment/synthetic_unseen_factors.yaml)
UNSEEN_FACTORS = ("angle", "width", "traffic", "headings", "parking", "median", "vehicles", "all")
#: the model families the factor worlds test: (their held-out test runs, the factor runs' suffix, the unseen runs,
#: what they are), each a folder pattern over ``{seed}`` or ``{suffix}`` (``_s<seed>``, empty for seed 0)
FACTOR_FAMILIES = {
    "v3": (ROOT / "results/claims_v3/runs/dp3_s{seed}", "dp3_s{seed}", RUNS / "unseen_dp3_s{seed}",
           "the claims study's main models"),
    "v5": (RUNS / "v5_ddp2_vkitti{suffix}", "v5_ddp2_vkitti{suffix}", RUNS / "unseen_v5_ddp2_vkitti{suffix}",
           "the two-process main job's models on the v5 worlds"),
    "v5_aug_long": (RUNS / "v5_aug_long_ddp2_vkitti{suffix}", "v5_aug_long_ddp2_vkitti{suffix}",
                    RUNS / "unseen_v5_aug_long_ddp2_vkitti{suffix}",
                    "the two-process job with SECOND's augmentation at 6000 steps on the v5 worlds"),
}
#: the training worlds with their KITTI drives' oblique-car shares (results/streets/kitti_headings/table.md, moderate
#: car-frames: 0001 30.7 %, 0018 0.0 %, 0006 44.4 %, 0020 0.3 %), through each world's angled-parking probability,
#: read off two generations per world (table_v5_drives.md: avenue 30.5 %, oldtown 0.5 %, suburb 45.1 %; arterial's
#: 4.9 % are crossing cars, already at probability 0); their own data folder, since the worlds differ from v5's
DRIVE_PARKING = [
    "data.train_dataset.root=${paths.data_dir}/synthetic_v5_drives/${relief.name}",
    "+data.prepare.splits.avenue.generator={angled_parking_prob: 0.37}",
    "+data.prepare.splits.avenue_val.generator=${data.prepare.splits.avenue.generator}",
    "data.prepare.splits.oldtown.generator.angled_parking_prob=0.0",
    "data.prepare.splits.suburb.generator.angled_parking_prob=0.675",
]

#: the street layout's knobs that published figures contradict (docs/streets.md, "The street layout"), set from them:
#: pedestrians zero-inflated as KITTI's labels (0.60 per frame, 23.8 % of frames with any; the share of streets with
#: any and the count fit on 600 layouts, results/streets/pedestrians/), the old town two-way with parking on both sides
#: as RASt 06 sizes it ((4.5..6.5 m lanes + 2 x 2.0 m parking) / 2), the suburb's sidewalks RASt 06's residential
#: 2.1-2.5 m; every world takes the pedestrians (val, test and unseen too); their own data folder
LAYOUT_V6 = [
    "data.train_dataset.root=${paths.data_dir}/synthetic_v6/${relief.name}",
    "+data.prepare.generator.pedestrian_prob=0.3",
    "data.prepare.generator.pedestrians=[1,11]",
    "data.prepare.splits.oldtown.generator.road_half_width=[4.25,5.25]",
    "data.prepare.splits.suburb.generator.sidewalk_width=[2.1,2.5]",
]

#: the data versions ``coverage`` can measure: their overrides of conf/data/synthetic.yaml (v5 is the default)
DATA_VERSIONS = {"v5": [], "v6": LAYOUT_V6}


def _family_folder(pattern: Path | str, seed: int) -> Path | str:
    """One seed's folder (or name) of a ``FACTOR_FAMILIES`` pattern."""
    return type(pattern)(str(pattern).format(seed=seed, suffix=f"_s{seed}" if seed else ""))


def _factor_runs(family: str, relief: str) -> list[tuple[str, str, list[str], str | None]]:
    """The ``factor_<factor>_<suffix>`` evaluations of one model family (``planned_runs``' rows): each unseen-world
    statistic on its own world, every seed's model at 0 curtains; a model trained by this study is waited for."""
    test, suffix, _, _ = FACTOR_FAMILIES[family]
    jobs = []
    for factor in UNSEEN_FACTORS:
        for seed in range(5):
            run = _family_folder(test, seed)
            jobs.append((f"factor_{factor}_{_family_folder(suffix, seed)}", "lc_active.evaluate",
                         ["+experiment=synthetic_unseen_factors", relief, f"data.test_dataset.worlds=[factor_{factor}]",
                          *_tested(_last(run)), "eval_curtains=0"], run.name if run.parent == RUNS else None))
    return jobs


def preset_generator(preset: str, world: str = "avenue") -> GeneratorConfig:
    """The generator of ``world`` (a split of conf/data/synthetic.yaml) under relief ``preset``."""
    cfg = compose_config(["+experiment=synthetic_3curtains", f"relief={preset}"], Path("/tmp/lc_streets"))
    p = OmegaConf.to_container(cfg.data.prepare, resolve=True)
    return world_generator(p["generator"], p["relief"], p["splits"][world].get("generator"))


def pose_statistics(cfg: GeneratorConfig, frames: int, seed: int = 99) -> dict:
    """Sampled attitude and beam-height statistics of ``frames`` layouts of ``cfg`` (see the module docstring)."""
    d = torch.tensor([20.0, 40.0, 70.0])
    heights, pitch, roll = [], [], []
    for i in range(frames):
        _, street = _layout(np.random.default_rng([seed, i]), cfg)
        road, rig = _relief_and_rig(cfg, street, seed, i)
        heights.append((beam_height_above_road(road, rig, d) - (cfg.camera_height - 0.3)).numpy())
        pitch.append(rig.pitch_deg + rig.grade_deg)
        roll.append(rig.roll_deg + rig.cross_deg)
    h = np.array(heights)
    return dict(beam={int(x): np.percentile(h[:, j], [5, 50, 95]) for j, x in enumerate(d.tolist())},
                pitch=(float(np.mean(pitch)), float(np.std(pitch))),
                roll=(float(np.median(roll)), float(np.std(roll))))  # fmt: skip


def pose_report(frames: int) -> str:
    lines = [f"# Pose and relief statistics ({frames} sampled layouts of the avenue world per preset)", "",
             "beam height above the road ahead less nominal 1.35 m, p5 / p50 / p95 (m); pitch against gravity "
             "mean / std (deg, nose up +); roll against gravity median / std (deg, right side down +)", "",
             "| preset | 20 m | 40 m | 70 m | pitch | roll |", "|---|---|---|---|---|---|"]  # fmt: skip
    for preset in PRESETS:
        st = pose_statistics(preset_generator(preset), frames)
        cells = [" / ".join(f"{v:+.2f}" for v in st["beam"][x]) for x in (20, 40, 70)]
        lines.append(f"| {preset} | {' | '.join(cells)} | {st['pitch'][0]:+.2f} / {st['pitch'][1]:.2f} | "
                     f"{st['roll'][0]:+.2f} / {st['roll'][1]:.2f} |")  # fmt: skip
    lines.append("| KITTI (source) | " + " | ".join(f"{a:+.2f} / – / {b:+.2f}" for a, b in KITTI_BEAM.values())
                 + " | – / 1.9 | +1.4 / 1.5 |")  # fmt: skip
    return "\n".join(lines) + "\n"


def moderate(scene) -> torch.Tensor:
    """(M,) bool: the scene's boxes that count at KITTI moderate (Car, native 2D height > 25 px, occlusion <= 1,
    truncation <= 0.3)."""
    height = (scene.bbox2d[:, 3] - scene.bbox2d[:, 1] + 1) / scene.image_scale
    car = torch.tensor([n == "Car" for n in scene.names], dtype=torch.bool)
    return car & (height > 25) & (scene.occluded <= 1) & (scene.truncated <= 0.3)


def coverage(preset: str, world: str, data_version: list[str] = ()) -> str:
    """The coverage table of ``preset``'s ``world`` (see the module docstring); ``data_version``: the overrides of a
    data version (``DATA_VERSIONS``; none: the default)."""
    scratch = Path("/tmp/lc_streets")
    cfg = compose_config(["+experiment=synthetic_unseen_factors", f"relief={preset}", f"data.test_dataset.worlds=[{world}]",
                          f"data.prepare.read=[[{world}]]", *data_version], scratch)  # generate only the world measured
    instantiate(cfg.data.prepare)()
    data = instantiate(cfg.data)
    data.setup("test")
    ds = data.dataset("test")
    sb, mb = single_beam_lidar(), multi_beam_lidar(64)
    rows = []  # (distance, sb points, mb points, box z-min, box z-max, centre z)
    for i in range(len(ds)):
        s = ds[i]
        keep = moderate(s)
        if not bool(keep.any()):
            continue
        boxes = s.boxes[keep].double()
        counts = []
        for lidar in (sb, mb):
            pts = cam_to_ego(lidar(s.depth[None], s.camera)[:, 1:4].double())
            counts.append(points_in_boxes(pts, boxes).sum(0) if len(pts) else torch.zeros(len(boxes)))
        dist = boxes[:, :2].norm(dim=-1)
        rows += list(zip(dist.tolist(), counts[0].tolist(), counts[1].tolist(),
                         (boxes[:, 2] - boxes[:, 5] / 2).tolist(), (boxes[:, 2] + boxes[:, 5] / 2).tolist(), boxes[:, 2].tolist()))  # fmt: skip
    r = np.array(rows)
    lines = [f"# {preset} preset, world {world}: {len(ds)} frames, {len(r)} moderate cars", "",
             "| distance (m) | cars | single beam >= 3 pts | 64 beams >= 3 pts |", "|---|---|---|---|"]  # fmt: skip
    for lo, hi in zip(DISTANCE_BINS[:-1], DISTANCE_BINS[1:]):
        m = (r[:, 0] >= lo) & (r[:, 0] < hi)
        if m.any():
            lines.append(f"| {lo:g}-{hi:g} | {int(m.sum())} | {100 * (r[m, 1] >= 3).mean():.1f} % | {100 * (r[m, 2] >= 3).mean():.1f} % |")
    lines.append(f"| all | {len(r)} | {100 * (r[:, 1] >= 3).mean():.1f} % | {100 * (r[:, 2] >= 3).mean():.1f} % |")
    out_range = (r[:, 3] < -3.0) | (r[:, 4] > 1.0)
    out_post = (r[:, 5] < -2.2) | (r[:, 5] > 0.8)
    lines += ["", f"box leaves the detector's z-range [-3, 1] m: {100 * out_range.mean():.2f} % of moderate cars "
              f"(top > 1: {100 * (r[:, 4] > 1.0).mean():.2f} %, bottom < -3: {100 * (r[:, 3] < -3.0).mean():.2f} %); "
              f"centre outside the post-processing z-range [-2.2, 0.8] m: {100 * out_post.mean():.2f} %",
              f"box centre z (ego, m): p1 {np.percentile(r[:, 5], 1):+.2f}, p50 {np.percentile(r[:, 5], 50):+.2f}, "
              f"p99 {np.percentile(r[:, 5], 99):+.2f}"]  # fmt: skip
    return "\n".join(lines) + "\n"


def _last(run: Path | str) -> Path:
    """The last checkpoint of a training run (a folder, or a run name under ``RUNS``)."""
    return RUNS / run / "checkpoints" / "last.ckpt"


def _tested(ckpt: Path | str) -> list[str]:
    """The overrides that test a checkpoint (a path or a shipped model's name): the sweep after 0..3 curtains."""
    return ["eval_curtains=3", "callbacks=default", f"ckpt_path={ckpt}"]


def planned_runs(presets: list[str]) -> list[tuple[str, str, list[str], str | None]]:
    """``(name, module, overrides, after)`` of the study's runs in the order they run; ``after`` is the training
    whose checkpoint an evaluation reads."""
    jobs = []
    for preset in presets:
        r, dp = f"relief={preset}", f"dp_{preset}"
        evaluate = _tested(_last(dp))
        jobs += [
            (dp, "lc_active.train", ["+experiment=synthetic_3curtains", r], None),
            (f"sb_{preset}", "lc_active.train", ["+experiment=synthetic_sb_only", r, "eval_curtains=3"], None),
            (f"mb64_{preset}", "lc_active.train",
             ["+experiment=synthetic_multibeam", r, "lidar.num_beams=64", "max_curtains=0", "eval_curtains=0"], None),
            (f"oracle_{preset}", "lc_active.evaluate", ["+experiment=synthetic_3curtains", r, "planner=oracle", *evaluate], dp),
            # the training worlds' validation frames, for the gap to the held-out world
            (f"val_dp_{preset}", "lc_active.evaluate", ["+experiment=synthetic_3curtains", r, *evaluate,
                                                         "data.test_dataset.worlds=${data.val_dataset.worlds}"], dp),
        ]  # fmt: skip
        if preset == "vkitti":  # the default: also on the world outside every training range
            jobs += [(f"unseen_dp_{preset}", "lc_active.evaluate", ["+experiment=synthetic_unseen_world", r, *evaluate], dp),
                     (f"unseen_oracle_{preset}", "lc_active.evaluate",
                      ["+experiment=synthetic_unseen_world", r, "planner=oracle", *evaluate], dp)]  # fmt: skip
            # findability (one controlled change): half the training curtains placed from ground truth, tested with DP
            mix = f"mix_{preset}"
            jobs += [(mix, "lc_active.train", ["+experiment=synthetic_3curtains", r, "planner=oracle", "planner.oracle_fraction=0.5",
                                               "eval_curtains=3"], None),
                     (f"{mix}_dp", "lc_active.evaluate", ["+experiment=synthetic_3curtains", r, *_tested(_last(mix))], mix)]
            # two more single changes: three times the training budget; the visibility-aware utility
            jobs += [(f"long_{preset}", "lc_active.train", ["+experiment=synthetic_3curtains", r, "trainer.max_steps=4500",
                                                            "eval_curtains=3"], None),
                     (f"vis_{preset}", "lc_active.train", ["+experiment=synthetic_visibility", r, "eval_curtains=3"], None),
                     (f"{dp}_s1", "lc_active.train", ["+experiment=synthetic_3curtains", r, "seed=1", "eval_curtains=3"], None),
                     (f"unseen_long_{preset}", "lc_active.evaluate", ["+experiment=synthetic_unseen_world", r,
                                                                      *_tested(_last(f"long_{preset}"))], f"long_{preset}")]
            # the detector learns one street: SECOND's global augmentation (mirror, rotation, scaling), two seeds, on the
            # held-out and the unseen world
            for seed in (0, 1):
                aug = f"aug_{preset}" + (f"_s{seed}" if seed else "")
                sweep = [] if seed == 0 else ["eval_curtains=3"]  # seed 0: the main job's command, as dp
                jobs += [(aug, "lc_active.train", ["+experiment=synthetic_3curtains", r, "augmentation=second", f"seed={seed}",
                                                   *sweep], None),
                         (f"unseen_{aug}", "lc_active.evaluate", ["+experiment=synthetic_unseen_world", r, *_tested(_last(aug))], aug)]
            # issue 23, item 2: the error oracle's curtains on the main job's model (seed 0: the shipped model, exported
            # from dp_vkitti)
            jobs += [(f"errors_{dp}", "lc_active.evaluate", ["+experiment=synthetic_3curtains", r, "planner=oracle_errors",
                                                             *_tested("synthetic_3curtains")], dp)]
            # issue 23, item 3: BatchNorm statistics frozen after the warm-up (training, curtain planning and evaluation
            # normalise alike), two seeds, against the main job's (population statistics at the end of fit)
            for seed in (0, 1):
                name = f"bnfrozen_{preset}" + (f"_s{seed}" if seed else "")
                ckpt = "synthetic_3curtains" if seed == 0 else _last(name)  # seed 0: the shipped model
                jobs += [(name, "lc_active.train", ["+experiment=synthetic_3curtains", r, "bn_statistics=frozen", f"seed={seed}",
                                                    "eval_curtains=3"], None),
                         (f"unseen_{name}", "lc_active.evaluate", ["+experiment=synthetic_unseen_world", r, *_tested(ckpt)], name)]
            # findability with the new default: trained with ground-truth curtains (every training curtain), tested
            # with them; does a car only curtains see become detectable? (curtain_diagnostics splits seen / missed)
            jobs += [("oracle_trained_vkitti", "lc_active.train", ["+experiment=synthetic_3curtains", r, "planner=oracle",
                                                                  "eval_curtains=3"], None)]  # fmt: skip
            # how returns enter the detector: curtain returns fused with the LiDAR's feature 1.0 instead of their intensity
            # (the paper's channel tells the detector where a point came from), seed 0 against bnfrozen_vkitti
            jobs += [("feature_one_vkitti", "lc_active.train", ["+experiment=synthetic_3curtains", r, "return_feature=one",
                                                                "eval_curtains=3"], None)]  # fmt: skip
            # curtain memory (the cells an earlier curtain of the frame passed through are worth nothing to the next) in
            # training too, seed 0; at evaluation only it made 3 curtains add over 1 on the five study models
            jobs += [("memory_vkitti", "lc_active.train", ["+experiment=synthetic_3curtains", r, "curtain_memory=true"], None)]
            # half of the training curtains from ground truth (frozen statistics; the earlier mix_vkitti ran before them),
            # five seeds. Its own test sweep uses the training's mixed planner, so it is no DP result: each model is
            # tested with DP, with DP + curtain memory and on the unseen world (against the claims study's dp3_s<seed>
            # and results/findability_slab/memory_dp3_s<seed>: benchmarks/paired_sweeps.py --welch)
            for seed in range(5):
                mixed = "mixfrozen_vkitti" + (f"_s{seed}" if seed else "")
                test = ["+experiment=synthetic_3curtains", r, *_tested(_last(mixed))]
                jobs += [(mixed, "lc_active.train", ["+experiment=synthetic_3curtains", r, "planner=oracle",
                                                     "planner.oracle_fraction=0.5", f"seed={seed}", "eval_curtains=3"], None),
                         (f"memory_{mixed}", "lc_active.evaluate", [*test, "curtain_memory=true"], mixed),
                         (f"dp_{mixed}", "lc_active.evaluate", test, mixed),
                         (f"unseen_memory_{mixed}", "lc_active.evaluate",
                          ["+experiment=synthetic_unseen_world", *test[1:], "curtain_memory=true"], mixed)]
            # issue 21: SECOND's augmentation again, now with frozen statistics (the aug runs above normalised with
            # population statistics at the end of fit, the earlier default), seed 0 against bnfrozen_vkitti
            jobs += [("augfrozen_vkitti", "lc_active.train", ["+experiment=synthetic_3curtains", r, "augmentation=second",
                                                              "eval_curtains=3"], None),
                     ("unseen_augfrozen_vkitti", "lc_active.evaluate", ["+experiment=synthetic_unseen_world", r,
                                                                        *_tested(_last("augfrozen_vkitti"))], "augfrozen_vkitti")]
            # issue 21 with intervals: the claims study's five main models (the main job at seeds 0..4) on the world
            # outside every training range (their held-out test sweeps: results/claims_v3/runs/dp3_s<seed>)
            for seed in range(5):
                jobs += [(f"unseen_dp3_s{seed}", "lc_active.evaluate", ["+experiment=synthetic_unseen_world", r,
                                                                        *_tested(_last(ROOT / "results/claims_v3/runs" / f"dp3_s{seed}"))], None)]
            # issue 21: the unseen world's statistics one at a time (conf/experiment/synthetic_unseen_factors.yaml), the
            # same five models at 0 curtains (the retention target's measure)
            jobs += _factor_runs("v3", r)
            # issue 21, one change against the main job: SECOND's per-object rotation (conf/augmentation/objects.yaml),
            # three seeds, on the held-out, the unseen and the angled-parking world (against dp3_s<seed>)
            for seed in range(3):
                name = "objects_vkitti" + (f"_s{seed}" if seed else "")
                test = [r, *_tested(_last(name))]
                jobs += [(name, "lc_active.train", ["+experiment=synthetic_3curtains", r, "augmentation=objects", f"seed={seed}",
                                                    "eval_curtains=3"], None),
                         (f"unseen_{name}", "lc_active.evaluate", ["+experiment=synthetic_unseen_world", *test], name),
                         (f"factor_parking_{name}", "lc_active.evaluate", ["+experiment=synthetic_unseen_factors", *test,
                                                                           "data.test_dataset.worlds=[factor_parking]"], name)]
            # issue 21: the main job at three times its budget again (long_vkitti ran before frozen statistics), on the
            # held-out and the unseen world: does a longer budget learn the oblique cars? Seed 0 first; seeds 1 and 2
            # later, against per-object rotation at the same budget (objects_long_vkitti[_s1, _s2])
            for seed in range(3):
                long = "long_frozen_vkitti" + (f"_s{seed}" if seed else "")
                jobs += [(long, "lc_active.train", ["+experiment=synthetic_3curtains", r, "trainer.max_steps=4500",
                                                    *([f"seed={seed}"] if seed else []), "eval_curtains=3"], None),
                         (f"unseen_{long}", "lc_active.evaluate", ["+experiment=synthetic_unseen_world", r,
                                                                   *_tested(_last(long))], long)]
            # issue 21, one change against the main job: anchors at four headings matched by rotated BEV IoU
            # (conf/model/second_cpu_headings.yaml), three seeds, on the held-out, the unseen and the angled-parking
            # world (against dp3_s<seed>)
            for seed in range(3):
                name = "headings4_vkitti" + (f"_s{seed}" if seed else "")
                test = [r, *_tested(_last(name)), "model=second_cpu_headings"]
                jobs += [(name, "lc_active.train", ["+experiment=synthetic_3curtains", r, "model=second_cpu_headings",
                                                    f"seed={seed}", "eval_curtains=3"], None),
                         (f"unseen_{name}", "lc_active.evaluate", ["+experiment=synthetic_unseen_world", *test], name),
                         (f"factor_parking_{name}", "lc_active.evaluate", ["+experiment=synthetic_unseen_factors", *test,
                                                                           "data.test_dataset.worlds=[factor_parking]"], name)]
            # issue 21: is a car at an oblique heading undetectable from one horizontal slice (its flank looks like an
            # aligned car's rear)? The 64-beam-only model again, now with frozen statistics and its checkpoint kept,
            # split by heading (results/streets/headings/run.sh)
            jobs += [("mb64_frozen_vkitti", "lc_active.train", ["+experiment=synthetic_multibeam", r, "lidar.num_beams=64",
                                                                "max_curtains=0", "eval_curtains=0"], None)]
            # issue 21: can the CPU-scale detector represent a car's heading at all? The main job on only the first 40
            # training frames (75 passes over each in its 1500 steps), probed on those same frames
            # (results/streets/regression/run.sh): a heading slope that stays low there is the model's, not the data's
            jobs += [("overfit40_vkitti", "lc_active.train", ["+experiment=synthetic_3curtains", r,
                                                              "+data.train_dataset.max_frames=40",
                                                              "trainer.check_val_every_n_epoch=15", "eval_curtains=3"], None)]
            # issue 21: per-object rotation at three times the budget (seeds 0-2, against long_frozen_vkitti; seeds 3 and 4
            # added later, against long_frozen_vkitti[_s1, _s2]): does it keep the aligned cars once it has the steps to
            # learn every heading?
            for seed in range(5):
                name = "objects_long_vkitti" + (f"_s{seed}" if seed else "")
                jobs += [(name, "lc_active.train", ["+experiment=synthetic_3curtains", r, "augmentation=objects",
                                                    "trainer.max_steps=4500", *([f"seed={seed}"] if seed else []),
                                                    "eval_curtains=3"], None),
                         (f"unseen_{name}", "lc_active.evaluate", ["+experiment=synthetic_unseen_world", r,
                                                                   *_tested(_last(name))], name)]
            # issue 23, item 1: a schedule from ground-truth to DP training curtains (lc_active/callbacks/oracle_schedule.py:
            # the ground-truth share falls linearly from 1 at the first step to 0 at the last), five seeds, tested like the
            # constant mixture above (mixfrozen_vkitti: the same number of ground-truth curtains, in another order)
            schedule = ["+experiment=synthetic_3curtains", r, "planner=oracle", "planner.oracle_fraction=1.0", "oracle_final_fraction=0.0"]
            for seed in range(5):
                name = "schedule_vkitti" + (f"_s{seed}" if seed else "")
                test = ["+experiment=synthetic_3curtains", r, *_tested(_last(name))]
                jobs += [(name, "lc_active.train", [*schedule, f"seed={seed}", "eval_curtains=3"], None),
                         (f"dp_{name}", "lc_active.evaluate", test, name),
                         (f"memory_{name}", "lc_active.evaluate", [*test, "curtain_memory=true"], name),
                         (f"unseen_memory_{name}", "lc_active.evaluate",
                          ["+experiment=synthetic_unseen_world", *test[1:], "curtain_memory=true"], name),
                         # the error oracle's curtains on it: the gain the DP's share is judged against (issue 23, item 5)
                         (f"errors_{name}", "lc_active.evaluate", [*test, "planner=oracle_errors"], name),
                         # and ground-truth curtains (every car worth 1)
                         (f"oracle_schedule_vkitti_s{seed}", "lc_active.evaluate", [*test, "planner=oracle"], name),
                         # the planner's map: the car probabilities instead of their entropy (curtains to likely cars)
                         (f"probability_{name}", "lc_active.evaluate", [*test, "utility=probability"], name)]
            # issue 23, "DP beats every baseline" on the schedule: each of the paper's seven baselines (first run: the three
            # strongest after one curtain in the claims study v3) trained on the same schedule towards its own curtains
            # (+planner@planner.fallback) and tested with them, three seeds, against schedule_vkitti[_s<seed>] (DP);
            # fixed 30 m, whose seeds spread most (std 1.6 after one curtain against 0.2-0.4), five like DP; fixed 15 m and
            # greedy with random ties, the two DP was not above with three seeds, five (seeds 3, 4 added after that result);
            # then seeds 3 and 4 for the other four too, so that every baseline has five (no sequential choice of seeds)
            for baseline in BASELINES:
                for seed in range(5):
                    name = f"schedule_{baseline}_vkitti" + (f"_s{seed}" if seed else "")
                    jobs += [(name, "lc_active.train", [*schedule, f"+planner@planner.fallback={baseline}", f"seed={seed}",
                                                        "eval_curtains=3"], None)]
                    if baseline == "random":  # the same models with DP curtains: the planner, or the training?
                        jobs += [(f"dp_{name}", "lc_active.evaluate",
                                  ["+experiment=synthetic_3curtains", r, *_tested(_last(name))], name)]
            # a pilot (one seed): the schedule with three times the steps (long_vkitti, the paper's training, gained +8.2
            # from one curtain at 4500 steps)
            jobs += [("schedule_long_vkitti", "lc_active.train", [*schedule, "trainer.max_steps=4500", "eval_curtains=3"], None)]
            # issue 23, the first curtain's aim: the schedule with an error head (lc_active/error_map.py) that learns the
            # error oracle's map from the detector's own detections; the detector is the schedule's (the head reads
            # detached features). errhead: trained on the entropy's curtains, tested paired with the DP on its entropy
            # (the run's own sweep), the DP on the head's map (utility=errors, no ground truth read) and the error oracle
            # (the bound); errtrain: the head's map also in training (its own sweep), tested with the entropy DP and the
            # error oracle. Tested as the schedule's models were (the schedule experiment would also set the oracle's
            # settings)
            oracle_errors = ["planner=oracle_errors"]
            for family, trained, tests in (("errhead", [], (("learned", ["utility=errors"]), ("errors", oracle_errors))),
                                           ("errtrain", ["utility=errors"], (("entropy", []), ("errors", oracle_errors)))):
                for seed in range(5):
                    name = f"{family}_schedule_vkitti" + (f"_s{seed}" if seed else "")
                    test = ["+experiment=synthetic_3curtains", r, "model.error_head=true", *_tested(_last(name))]
                    jobs += [(name, "lc_active.train", ["+experiment=synthetic_gt_schedule_errors", r, *trained, f"seed={seed}",
                                                        "eval_curtains=3"], None)]
                    jobs += [(f"{prefix}_{name}", "lc_active.evaluate", [*test, *extra], name) for prefix, extra in tests]
                    if family == "errhead" and seed == 0:  # where the error oracle's gain lies: on missed cars, on FPs
                        jobs += [(f"errors_{kind}_{name}", "lc_active.evaluate", [*test, *oracle_errors, f"planner.{weight}=0"], name)
                                 for kind, weight in (("missedonly", "fp_weight"), ("fponly", "missed_weight"))]
            # issue 21, one change against the main job: box residuals and direction trained only on the positives of
            # cars the input cloud has a point on (model.regress_min_points=1; 57 % of the positives sit on cars without
            # one, results/streets.md section 9), five seeds, on the held-out and the unseen world (against dp3_s<seed>)
            for seed in range(5):
                name = "haspoints_vkitti" + (f"_s{seed}" if seed else "")
                jobs += [(name, "lc_active.train", ["+experiment=synthetic_3curtains", r, "model.regress_min_points=1",
                                                    f"seed={seed}", "eval_curtains=3"], None),
                         (f"unseen_{name}", "lc_active.evaluate", ["+experiment=synthetic_unseen_world", r,
                                                                   *_tested(_last(name)), "model.regress_min_points=1"], name)]
            # issues 21 and 23: the main job on both cores (trainer=ddp_cpu: two one-thread processes of one cloud each,
            # the same global batch of 2) with twice its steps; five seeds against the main job's
            # (results/claims_v3/runs/dp3_s<seed>). Then issue 23, one change against it: the schedule from ground-truth
            # to DP training curtains (as schedule_vkitti above; tested with DP, the schedule's last share being 0, and
            # with DP + memory). Each tested on the unseen world and with the error oracle. Run alone (--jobs 1): each
            # training takes both cores
            two_processes = ["trainer=ddp_cpu", "data.batch_size=1"]
            unseen = ("unseen", "+experiment=synthetic_unseen_world", [])
            memory = ("memory", "+experiment=synthetic_3curtains", ["curtain_memory=true"])
            errors = ("errors", "+experiment=synthetic_3curtains", ["planner=oracle_errors"])
            unseen_errors = ("unseen_errors", "+experiment=synthetic_unseen_world", ["planner=oracle_errors"])
            # one DP and one error-oracle curtain on the angled-parking world alone (factor_parking), where the §21
            # models lose their retention
            parking = tuple((prefix, "+experiment=synthetic_unseen_factors",
                             ["data.test_dataset.worlds=[factor_parking]", "eval_curtains=1", *planner])
                            for prefix, planner in (("parking_dp", []), ("parking_errors", ["planner=oracle_errors"])))
            plans = [(family, seed, trained, tests)
                     for family, trained, tests in (("ddp2_vkitti", ["+experiment=synthetic_3curtains", r], (unseen, errors)),
                                                    ("schedule2_vkitti", schedule, (unseen, memory, errors)))
                     for seed in range(5)]
            # Every run above read the v3 worlds (re-run them at commit 5a33f71). Issue 21, item 3, one change at a time:
            # the v4 worlds (street angle and vehicle headings fit to KITTI's drives, docs/streets.md "Headings"; re-run
            # them at commit 0525a7f), then the v5 worlds (v4 with the vehicles' sizes and class mix from KITTI's labels,
            # "Vehicles"). The two-process main job on each, tested as ddp2_vkitti was
            # Then issue 23 on v5: the schedule from ground-truth to DP training curtains on two processes (schedule2_vkitti
            # on v5; seed 0 first, a pilot)
            plans += [("v4_ddp2_vkitti", seed, ["+experiment=synthetic_3curtains", r], (unseen, errors)) for seed in range(3)]
            # (the error oracle on the unseen world and the angled-parking world's curtains added with §21, evaluation only)
            plans += [("v5_ddp2_vkitti", seed, ["+experiment=synthetic_3curtains", r], (unseen, errors, unseen_errors, *parking))
                      for seed in range(5)]
            plans += [("v5_schedule2_vkitti", seed, schedule, (unseen, memory, errors)) for seed in range(5)]
            # issue 21 on v5, one change against v5_ddp2_vkitti (§17): each training world with the oblique-car share
            # of the KITTI drive it stands for, through its angled-parking probability (DRIVE_PARKING), in its own
            # data folder; the val, test and unseen worlds unchanged
            plans += [("v5_drives_ddp2_vkitti", seed, ["+experiment=synthetic_3curtains", r, *DRIVE_PARKING], (unseen,))
                      for seed in range(3)]
            # issue 21 on v5, the next data version (§18): the street layout's knobs that published figures contradict,
            # set from them (LAYOUT_V6), against v5_ddp2_vkitti; each world's own test and unseen frames
            unseen6, errors6 = ((name, experiment, [*extra, *LAYOUT_V6]) for name, experiment, extra in (unseen, errors))
            plans += [("v6_ddp2_vkitti", seed, ["+experiment=synthetic_3curtains", r, *LAYOUT_V6], (unseen6, errors6))
                      for seed in range(5)]
            # issue 21 on v5, one change against v5_ddp2_vkitti (§19): SECOND's global augmentation (rotation U[-45, 45]
            # degrees, scaling, mirror), which stalled the one-process job at 1500 steps before BatchNorm was frozen (§6)
            plans += [("v5_aug_ddp2_vkitti", seed, ["+experiment=synthetic_3curtains", r, "augmentation=second"], (unseen,))
                      for seed in range(5)]
            # issue 21 on v5 (§20): the same two families at twice the steps (6000), two seeds each (all one session's
            # time held), a pilot of whether the augmentation's cost on the aligned cars is the budget's; the error
            # oracle's curtains on them added after the pilot's tables (evaluation only). Then (§21) the augmented
            # family, the candidate for the shipped model, to five seeds, and the error oracle on the unseen world
            # too: what curtains could add there. And a pilot (one seed) at three times the steps (9000): the augmented
            # detector turns a third as many of the cars only a curtain reached into detections as the main job, at
            # 3000 and at 6000 steps alike (results/streets.md §21): is that too the budget's? Then (§22) one change
            # against the augmented 6000-step family: SECOND's full recipe, per-object rotation before the global one
            # (angled parking alone is that family's whole unseen-world drop; a global turn keeps each car on its
            # row's heading, an object turn does not). Then one change against that: the object turn over every heading
            # (U[-90, 90] degrees instead of SECOND's U[-45, 45]): the detectors score a crossing car (90 degrees from
            # the ego's axis) higher on the anchors across it than along it, and no turn of at most 45 degrees makes a
            # crossing car out of the many aligned ones (§22)
            anyturn = ["augmentation=second_full", "augmentation.steps.0.rotation_deg=90.0"]
            # Then (§23) one change against the augmented 6000-step family: anchors at four headings (0, 45, 90, 135
            # degrees, matched by rotated IoU; §9 tried them without augmentation at 1500 steps). With two headings a
            # car nearest 90 degrees is boxed on the 0-degree anchors (§22); the global turn puts 46 % of the training
            # positives on the 45- and 135-degree anchors (results/streets/anchor_positives.md), so each oblique car
            # has an anchor within 22.5 degrees that its training taught. Its tests name the model too
            four = ["model=second_cpu_headings"]
            # Then (§24) one change against the augmented 6000-step family: the RPN twice as wide (64 filters instead of
            # the CPU preset's 32; the paper's has 128). A linear probe on the 32 channels the class head reads tells a
            # crossing car's heading no better than the head does in total: it trades aligned cars for crossing ones
            # (results/streets/heading_probe). Does a wider RPN hold more of the heading? Its tests name the width too
            wide = ["model.rpn_filters=64", "model.rpn_upsample_filters=64"]
            # Then (§24) one change against the augmented 6000-step family: a class head that scores each cell for a
            # car apart from its heading (one objectness sigmoid and a softmax over the anchor headings), as the probe
            # found the 64-filter model's per-anchor sigmoid at 90 degrees never winning where a plain linear reader of
            # the same features picks half those cars' heading. Its tests name the head too
            factored = ["model.class_head=heading"]
            # (family, augmentation, model (training and tests), seeds, extra tests, training steps)
            plans += [(family, seed, ["+experiment=synthetic_3curtains", r, *aug, *model],
                       tuple((prefix, experiment, [*extra, *model])
                             for prefix, experiment, extra in (unseen, errors, unseen_errors, *more)), steps)
                      for family, aug, model, seeds, more, steps in (
                          ("v5_long_ddp2_vkitti", [], [], 2, (), 6000),
                          ("v5_aug_long_ddp2_vkitti", ["augmentation=second"], [], 5, parking, 6000),
                          ("v5_aug_9000_ddp2_vkitti", ["augmentation=second"], [], 1, (), 9000),
                          ("v5_augfull_long_ddp2_vkitti", ["augmentation=second_full"], [], 5, parking, 6000),
                          ("v5_augany_long_ddp2_vkitti", anyturn, [], 5, parking, 6000),
                          ("v5_aug4h_long_ddp2_vkitti", ["augmentation=second"], four, 5, parking, 6000),
                          ("v5_aug64_long_ddp2_vkitti", ["augmentation=second"], wide, 5, parking, 6000),
                          ("v5_aughead_long_ddp2_vkitti", ["augmentation=second"], factored, 5, parking, 6000))
                      for seed in range(seeds)]
            for family, seed, trained, tests, *steps in plans:  # training steps: the one-process main job's twice
                name = family + (f"_s{seed}" if seed else "")  # (3000) unless a plan names its own
                jobs += [(name, "lc_active.train", [*trained, *two_processes, f"trainer.max_steps={steps[0] if steps else 3000}",
                                                    f"seed={seed}", "eval_curtains=3"], None)]
                jobs += [(f"{prefix}_{name}", "lc_active.evaluate", [experiment, r, *_tested(_last(name)), *extra], name)
                         for prefix, experiment, extra in tests]
            # issue 21 on v5: where the retention drop comes from, the unseen world's statistics one at a time
            # (as factor_<factor>_dp3_s<seed> above), on the five v5 main models at 0 curtains
            jobs += _factor_runs("v5", r)
            # §21: the same on the five augmented 6000-step models
            jobs += _factor_runs("v5_aug_long", r)
    return jobs


def _done(name: str) -> bool:
    return (RUNS / name / "sweep_test.csv").is_file()


def run_all(presets: list[str], jobs: int, only: list[str] | None) -> None:
    """Run the planned runs not yet done, ``jobs`` at a time, each with one torch thread; an evaluation starts
    once the training it reads has finished."""
    plan = [j for j in planned_runs(presets) if (only is None or j[0] in only) and not _done(j[0])]
    if only is not None:  # in the order given
        plan.sort(key=lambda j: only.index(j[0]))
    env = {**os.environ, "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "WANDB_MODE": "disabled"}
    running: dict[str, tuple[subprocess.Popen, float]] = {}
    RUNS.mkdir(parents=True, exist_ok=True)
    while plan or running:
        for name, (proc, t0) in list(running.items()):
            if proc.poll() is not None:
                del running[name]
                state = "done" if proc.returncode == 0 and _done(name) else f"FAILED (rc {proc.returncode})"
                print(f"{name}: {state} in {(time.time() - t0) / 60:.1f} min (log {RUNS / (name + '.log')})", flush=True)
        ready = [j for j in plan if j[3] is None or _done(j[3])]
        while len(running) < jobs and ready:
            name, module, overrides, _ = job = ready.pop(0)
            plan.remove(job)
            cmd = [sys.executable, "-m", module, *overrides, f"hydra.run.dir={RUNS / name}"]
            print(f"{name}: {' '.join(cmd[1:])}", flush=True)
            with open(RUNS / f"{name}.log", "w") as log:
                log.write(" ".join(cmd) + "\n")  # the first line names the command (lc_active.pretrained export reads it)
                log.flush()
                running[name] = (subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, env=env, cwd=ROOT), time.time())
        if not running and plan:
            raise SystemExit(f"cannot start {[j[0] for j in plan]}: the trainings they read did not finish")
        time.sleep(5)


def _table(name: str) -> dict[int, dict[str, float]]:
    with open(RUNS / name / "sweep_test.csv") as f:
        return {int(r["curtains"]): {k: float(v) for k, v in r.items() if k != "curtains"} for r in csv.DictReader(f)}


def report(presets: list[str]) -> str:
    """Markdown tables of every finished run (3D/BEV AP@0.5/0.7 moderate, R11 and R40, after 0 / 1 / 3 curtains)."""
    keys = [f"{m}/moderate/iou{t}/{ap}" for ap in ("R11", "R40") for m in ("3d", "bev") for t in ("0.5", "0.7")]
    head = " | ".join(f"{k.split('/')[0].upper()}@{k.split('/')[2][3:]} {k.split('/')[3]}" for k in keys)
    lines = [f"| run | curtains | {head} |", "|---|---|" + "---|" * len(keys)]
    for name, *_ in planned_runs(presets):
        if not _done(name):
            lines.append(f"| {name} | not run | " + " | ".join("" for _ in keys) + " |")
            continue
        table = _table(name)
        for k in (0, 1, 3):
            if k in table:
                lines.append(f"| {name} | {k} | " + " | ".join(f"{table[k][c]:.1f}" for c in keys) + " |")
    return "\n".join(lines) + "\n"



def _difference(d) -> str:
    """A difference's mean with its 95 % interval (``+1.2 [+0.3, +2.1] real``), or its mean alone if unknown."""
    return f"{d.mean:+.1f} [{d.low:+.1f}, {d.high:+.1f}]" + (" real" if d.real else "") if d.known else f"{d.mean:+.1f}"


def factors_report(family: str = "v3", seeds: tuple[int, ...] = tuple(range(5))) -> str:
    """Markdown table of the ``factor_*`` runs of one model ``family`` (``FACTOR_FAMILIES``): each world's 3D AP@0.5
    moderate at 0 curtains over the five models (mean and 95 % t-interval), its retention of the same model's held-out
    test AP (seed by seed) and the paired difference to it."""
    def ap(pattern: Path | str, metric: str) -> list[float]:
        return [read_sweep(_family_folder(pattern, s) / "sweep_test.csv")[0][metric] for s in seeds]

    test, suffix, unseen, what = FACTOR_FAMILIES[family]
    worlds = [("test (held-out; the reference)", test)] + [(f"factor_{f}", RUNS / f"factor_{f}_{suffix}") for f in UNSEEN_FACTORS]
    worlds.append(("unseen (its own seed)", unseen))
    r11, r40 = "3d/moderate/iou0.5/R11", "3d/moderate/iou0.5/R40"
    ref = ap(test, r11)
    lines = [f"3D AP@0.5 moderate at 0 curtains, {what} (seeds {list(seeds)}); mean [95 % t-interval]",
             "", "| world | R11 | R40 | retention of the test AP (R11) | minus the test AP (R11, paired) |", "|---|---|---|---|---|"]
    for name, pattern in worlds:
        if not all((_family_folder(pattern, s) / "sweep_test.csv").is_file() for s in seeds):
            lines.append(f"| {name} | not run | | | |")
            continue
        a, b = ap(pattern, r11), ap(pattern, r40)
        ret = t_interval([100 * x / y for x, y in zip(a, ref)])
        diff = _difference(paired(a, ref))
        lines.append(f"| {name} | {t_interval(a)} | {t_interval(b)} | {ret} % | {diff} |")
    return "\n".join(lines) + "\n"


def compare_families(base: str, new: str, seeds: list[int], runs: Path = RUNS) -> str:
    """Two model families of ``runs`` (training run ``<family>[_s<seed>]``, its unseen-world run ``unseen_<...>``)
    over the seeds both have done: 3D AP@0.5 moderate after 0 / 1 / 3 DP curtains on the held-out test and the unseen
    world, the retention (unseen / test at 0 curtains) and one curtain's gain on each, the gain of the error
    oracle's curtain on each where every seed compared has its ``errors_`` and ``unseen_errors_`` runs, and the
    angled-parking world (``factor_parking``) at 0 curtains, its retention and one DP curtain's gain there where every
    seed has its ``parking_dp_`` run; mean [95 % t-interval] over seeds, the difference ``new - base`` by Welch
    (different models)."""
    families = {f: {s: sweeps for s, *sweeps in seed_family(runs, f, ("unseen",), seeds)} for f in (base, new)}
    done = sorted(set(families[base]) & set(families[new]))
    if not done:
        raise SystemExit(f"no seed of {seeds} has both {base} and {new} with their unseen runs done (under {runs})")
    oracle = {f: {s: sweeps for s, _, *sweeps in seed_family(runs, f, ("errors", "unseen_errors"), done)} for f in (base, new)}
    with_oracle = all(sorted(oracle[f]) == done for f in (base, new))
    parking = {f: {s: sweeps[0] for s, _, *sweeps in seed_family(runs, f, ("parking_dp",), done)} for f in (base, new)}
    with_parking = all(sorted(parking[f]) == done for f in (base, new))
    lines = [f"`{new}` against `{base}`, seeds {done}: 3D AP@0.5 moderate, mean [95 % t-interval] over seeds "
             "(one seed: its value); difference: Welch"]
    for metric in ("R11", "R40"):
        key = f"3d/moderate/iou0.5/{metric}"
        rows = [world_rows([families[f][s][0] for s in done], [families[f][s][1] for s in done], key) for f in (base, new)]
        if with_oracle:
            for r, f in zip(rows, (base, new)):
                for i, world in enumerate(("test", "unseen")):
                    gains = [oracle[f][s][i][1][key] - oracle[f][s][i][0][key] for s in done]
                    r[f"{world}: the error oracle's curtain adds"] = gains
        if with_parking:
            for r, f in zip(rows, (base, new)):
                r["angled parking k=0"] = [parking[f][s][0][key] for s in done]
                r["angled parking retention at 0 (%)"] = [100 * parking[f][s][0][key] / families[f][s][0][0][key] for s in done]
                r["angled parking: one curtain adds"] = [parking[f][s][1][key] - parking[f][s][0][key] for s in done]
        lines += ["", f"| {metric} | `{base}` | `{new}` | difference | per seed (`{new}`) |", "|---|---|---|---|---|"]
        for row in rows[0]:
            a, b = rows[0][row], rows[1][row]
            diff = _difference(welch(b, a))
            lines.append(f"| {row} | {t_interval(a)} | {t_interval(b)} | {diff} | {' / '.join(f'{x:.1f}' for x in b)} |")
    return "\n".join(lines) + "\n"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = p.add_subparsers(dest="part", required=True)
    a = sub.add_parser("pose")
    a.add_argument("--frames", type=int, default=2000)
    c = sub.add_parser("coverage")
    c.add_argument("--presets", nargs="+", default=list(PRESETS))
    c.add_argument("--worlds", nargs="+", default=["test"])
    c.add_argument("--data", choices=sorted(DATA_VERSIONS), default="v5", help="the data version (default: v5, the default data)")
    r = sub.add_parser("runs")
    r.add_argument("--presets", nargs="+", default=["vkitti", "kitti", "flat"])
    r.add_argument("--jobs", type=int, default=2)
    r.add_argument("--only", nargs="+", help="these runs only, in this order")
    f = sub.add_parser("factors")
    f.add_argument("--family", choices=list(FACTOR_FAMILIES), default="v3")
    m = sub.add_parser("compare", help="two model families on the test and the unseen world (Welch)")
    m.add_argument("base")
    m.add_argument("new")
    m.add_argument("--seeds", nargs="+", type=int, default=list(range(5)))
    m.add_argument("--out", type=Path, help="also write the table here")
    t = sub.add_parser("report")
    t.add_argument("--presets", nargs="+", default=["vkitti", "kitti", "flat"])
    args = p.parse_args()
    if args.part == "runs":
        return run_all(args.presets, args.jobs, args.only)
    if args.part == "factors":
        text = factors_report(args.family)
        (OUT / ("unseen_factors.md" if args.family == "v3" else f"unseen_factors_{args.family}.md")).write_text(text)
        return print(text)
    if args.part == "compare":
        text = compare_families(args.base, args.new, args.seeds)
        if args.out:
            args.out.parent.mkdir(parents=True, exist_ok=True)
            args.out.write_text(text)
        return print(text)
    if args.part == "report":
        text = report(args.presets)
        (OUT / "tables.md").write_text(text)
        return print(text)
    torch.set_num_threads(1)
    OUT.mkdir(parents=True, exist_ok=True)
    if args.part == "pose":
        text = pose_report(args.frames)
        (OUT / "pose.txt").write_text(text)
        print(text)
    else:
        for preset in args.presets:
            for world in args.worlds:
                text = coverage(preset, world, DATA_VERSIONS[args.data])
                suffix = "" if args.data == "v5" else f"_{args.data}"
                (OUT / f"coverage_{preset}_{world}{suffix}.txt").write_text(text)
                print(text)


if __name__ == "__main__":
    main()
