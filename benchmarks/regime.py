"""The regime study: how much any curtain can add, and whether the detector uses what curtains see.

    python benchmarks/regime.py [--jobs 2] [--steps 1500] [--out results/regime] [--only NAME ...] [--report-only]

Trains, with the real entry point and the default synthetic data (one torch thread per job):

* ``sb_only``: the single-beam LiDAR alone (K = 0), the floor;
* ``beam64``: a 64-beam LiDAR alone (K = 0), what dense sensing reaches: the headroom;
* ``oracle3``: single beam + k ~ U{0..3} curtains placed by the oracle (ground truth) during training;
* ``dp3``: single beam + k ~ U{0..3} DP curtains on the detector's own entropy (the paper's method);

then evaluates each checkpoint with ``python -m lc_active.evaluate`` (the curtain sweep only) with the
planners that matter: DP and oracle curtains, 0..3 of them. Every number uses the paper's measurement:
KITTI difficulty at native resolution, the paper's range (70.4 m x +-40 m), the original simulator's
curtain band, 11-point AP at moderate (R40 beside it). Writes ``<out>/regime.md`` (and copies it to
``results/regime.md`` when ``--out`` is the default). A run or evaluation whose outputs exist is not
repeated, so the study resumes where it stopped.
"""

from __future__ import annotations

import argparse
import platform
import shlex
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from reproduce import ROOT, job_env, mean_std, prepare_data, read_sweep  # noqa: E402

MAIN = "+experiment=synthetic_3curtains"
TRAIN = {
    "sb_only": ["+experiment=synthetic_sb_only"],
    "beam64": ["+experiment=synthetic_sb_only", "lidar=multi_beam", "lidar.num_beams=64", "task_name=synthetic_beam64"],
    "oracle3": [MAIN, "planner=oracle", "task_name=synthetic_oracle3"],
    "dp3": [MAIN],
}
# item 5's candidate causes, one change each against oracle3 (trained and evaluated with oracle curtains)
ORACLE = [MAIN, "planner=oracle"]
INVESTIGATIONS = {
    "oracle3_scene": [*ORACLE, "curtain.return_position=scene", "task_name=synthetic_oracle3_scene"],
    "oracle3_n160": [*ORACLE, "planner.n_nodes=160", "task_name=synthetic_oracle3_n160"],
    "oracle3_one": [*ORACLE, "return_feature=one", "task_name=synthetic_oracle3_one"],
    # training curtains: half from ground truth, half by the DP on the detector's entropy (no GT shortcut)
    "mix3": [*ORACLE, "planner.oracle_fraction=0.5", "task_name=synthetic_mix3"],
    # the feature-channel finding carried to the paper's method: DP curtains, returns fused with feature 1.0
    "dp3_one": [MAIN, "return_feature=one", "task_name=synthetic_dp3_one"],
    # the two best changes together: feature 1.0 and half the training curtains from the DP on entropy
    "mix3_one": [*ORACLE, "planner.oracle_fraction=0.5", "return_feature=one", "task_name=synthetic_mix3_one"],
    # the spread: oracle3_one with another seed (weights, sample order, k draws, curtains)
    "oracle3_one_seed1": [*ORACLE, "return_feature=one", "seed=1", "task_name=synthetic_oracle3_one"],
    # against oracle3_one: the training budget (2x the steps), and the physical sheet (half the band, so half
    # the distance between a return's reported curtain point and the surface)
    "oracle3_one_long": [*ORACLE, "return_feature=one", "trainer.max_steps=3000", "task_name=synthetic_oracle3_one_long"],
    "oracle3_one_phys": [*ORACLE, "curtain=physical", "return_feature=one", "task_name=synthetic_oracle3_one_phys"],
    # against oracle3_one: the paper's 0.05 m voxels instead of the CPU preset's 0.08 m (BEV 200 x 176, 0.4 m cells)
    "oracle3_one_v05": [*ORACLE, "return_feature=one", "model.voxel_size=[0.05,0.05,0.1]", "task_name=synthetic_oracle3_one_v05"],
    # the paper's method on the physical sheet (trained and evaluated with it)
    "dp3_phys": [MAIN, "curtain=physical", "task_name=synthetic_dp3_phys"],
}
TRAIN.update(INVESTIGATIONS)
# evaluation name -> (trained run, planner, curtains)
EVALS = {
    "sb_only@dp": ("sb_only", "dp", 3),
    "sb_only@oracle": ("sb_only", "oracle", 3),
    "beam64": ("beam64", "dp", 0),
    "oracle3@oracle": ("oracle3", "oracle", 3),
    "oracle3@dp": ("oracle3", "dp", 3),
    "dp3@dp": ("dp3", "dp", 3),
    "dp3@oracle": ("dp3", "oracle", 3),
    **{f"{name}@oracle": (name, "oracle", 3) for name in INVESTIGATIONS},
    "mix3@dp": ("mix3", "dp", 3),
    "dp3_one@dp": ("dp3_one", "dp", 3),
    "mix3_one@dp": ("mix3_one", "dp", 3),
    "dp3_phys@dp": ("dp3_phys", "dp", 3),
    # beyond the paper (issue 13): the DP model's curtains placed on the visibility-aware utility
    "dp3@dp_visibility": ("dp3", "dp", 3),
    # the DP model under oracle curtains whose returns sit nearer the surface: the scene point itself (not
    # physical), and the physical sheet (half the band); the model is the same, only the returns change
    "dp3@oracle_scene": ("dp3", "oracle", 3),
    "dp3@oracle_physical": ("dp3", "oracle", 3),
}
EVAL_EXTRA = {"dp3@dp_visibility": ["+experiment=synthetic_visibility"],  # composes utility=visibility, p0
              "dp3@oracle_scene": [MAIN, "curtain.return_position=scene"],
              "dp3@oracle_physical": [MAIN, "curtain=physical"]}
INVESTIGATION = """## Investigation (issue: curtain returns must become evidence)

Each line changes one thing against the row above it and is measured on the 200 held-out test frames.

1. **Headroom first (data v1 -> v2).** With the new measurement alone (native-resolution difficulty, 70.4 m
   range, original band) on the v1 streets, the single-beam-only model scored 86.9 3D AP@0.5 (R11) and a
   64-beam LiDAR 90.9 (`results/regime_v1/regime.md`): no room for any curtain. The v2 streets (to 70 m, hedge
   medians at beam height, angled parking, a held-out test world) bring the single beam to 63.9 while 64 beams
   reach 89.5: 25.6 points of headroom. A model trained only on the single beam collapses when curtain returns
   appear (63.9 -> 38.5 after one oracle curtain): it never saw them.
2. **Can a curtain reach the cars?** One oracle curtain on the paper's 80-node graph reaches 71 % of the cars
   (`benchmarks/node_spacing.py`): the nodes are 0.85 m apart while a surface returns only within a few cm
   (near) to ~1 m (far) of the curtain. 160 nodes reach 86 %, 320 92 % (at 1.5x / 3x the planning time).
3. **Oracle curtains in training, first form** (oracle weighting cars by all points already on them, incl. the
   single beam): 62.8 -> 64.1 after one oracle curtain (R40 +6.2); its curtains go to the cars the beam saw
   least, which are mostly *hard* (hard R40 +17) and do not count at moderate
   (`superseded_oracle_lidar_evidence/`). The oracle now counts only curtain returns as evidence, so its first
   curtain is the DP on the GT surfaces with every car alike.
4. **`oracle3`, trained and evaluated with oracle curtains: 64.1 -> 61.6 (R11), R40 62.0 -> 64.4.** Hard cars
   gain (R40 41.9 -> 56.0) but easy ones lose (70.8 -> 63.5). On the training world's validation frames the
   same model gains +8.4 (R11). `benchmarks/evidence.py`: after the curtain, false positives away from any
   labelled object rise from 0.09 to 0.15 per frame on the held-out world (0.04 -> 0.06 on the training
   world), and the recall of easy cars does not change (76 -> 78 % at BEV IoU 0.5). The detector learned a
   shortcut: oracle training curtains return almost only on cars, and the intensity channel marks curtain
   returns, so "a curtain return here" alone reads as "car"; the held-out world's medians and walls, crossed by
   the curtain on its way between cars, then become cars.
5. **Candidate causes, one at a time (each trained and evaluated with oracle curtains, one change to 4):**
   - *returned position* (`curtain.return_position=scene`, the surface point instead of the curtain point; not
     something a device can report): 63.1 -> 68.3 (+5.2; R40 +10.0). The curtain point is up to 0.8 x the band
     away from the surface (~0.5 m at 30 m), which blurs the car's shape;
   - *node spacing* (`planner.n_nodes=160`): 64.0 -> 60.2 (-3.8): reaching more cars does not help while
     returns are not read as evidence of shape;
   - *feature channel* (`return_feature=one`: curtain returns enter with the LiDAR's feature 1.0, so the
     detector can tell them from LiDAR points only by their geometry): **57.7 -> 67.3 (+9.5; R40 59.7 -> 68.3,
     +8.6; easy +3.0, moderate +8.6, hard +19.9)**: the largest gain, and the only change that also helps easy
     cars on the held-out world; just short of the +10 target at R11;
   - *training curtains* (`mix3`: half the training curtains from ground truth, half by the DP on entropy, so
     returns on walls, medians and the ground are seen too): 63.0 -> 65.0 (+2.1; R40 +3.6): mixing removes part
     of the shortcut (easy cars lose 1.9 instead of 7.3 at R40), less than the feature change;
   - *seed* (`oracle3_one_seed1`, the feature-1.0 model with seed 1): 58.0 -> 68.2 (+10.3; R40 +13.1); over
     the two seeds **+9.9 ± 0.5 (R40 +10.8 ± 3.2)**: at the target, not reliably above it;
   - *how returns enter the detector* (`benchmarks/voxel_budget.py`, `voxel_budget.txt`, 40 frames): the voxel
     caps never bind (at most 1503 voxels per frame after 3 oracle curtains, against 17000 in training and
     40000 in evaluation); after one oracle curtain 99.7 % of the returns on cars reach the detector (the rest
     are the 6th+ point of a voxel); 0.2 % of the voxels with returns also hold LiDAR points, so the voxel mean
     does not dilute them; the ~10 % of returns outside the detector's range are above z = 1 m or beyond
     70.4 m, none on a car. Ruled out;
   - *training budget* (`oracle3_one_long`, 3000 steps): 64.4 -> 74.1 (+9.7; R40 +9.0): every AP rises by
     ~7 points with or without the curtain, the curtain's gain does not change. Not what limits the gain;
   - *the physical sheet* (`oracle3_one_phys`, `curtain=physical` in training and evaluation: half the band,
     so half the distance from a return to the surface): 63.2 -> 67.0 (+3.8; R40 +7.5): the 0-curtain AP is
     5.5 points higher than `oracle3_one`'s and the 1-curtain AP the same;
   - *voxel size* (`oracle3_one_v05`, the paper's 0.05 m voxels, BEV 200 x 176 of 0.4 m): 59.2 -> 58.8 (-0.4;
     R40 +2.5), at 2.6x the step time (39 min): at this budget the finer grid does worse with and without
     curtains. The CPU preset's 0.08 m voxels are not what limits the gain;
   - *the two best changes together* (`mix3_one`: feature 1.0 and half the training curtains by the DP):
     63.0 -> 63.0 (+0.0; R40 +3.2): worse than either alone. DP training curtains put 86 % of their returns
     off the cars, so a detector that cannot tell returns from LiDAR points by their feature learns to
     discount them.
6. **Are curtain returns evidence now? Yes** (`benchmarks/evidence.py`, 200 test frames, `evidence_*.txt`).
   The cars one oracle curtain reaches are found (a detection at BEV IoU >= 0.5) far more often after it, the
   cars it misses exactly as often (the control):

   | model | reached, moderate | reached, not moderate | missed | loose boxes / frame |
   |---|---|---|---|---|
   | `dp3` (DP-trained) | 66.9 -> 71.9 % | 17.1 -> 42.3 % | 79.0 -> 79.0 % | 0.47 -> 0.73 |
   | `oracle3_one` | 60.5 -> 74.7 % | 12.3 -> 60.0 % | 77.0 -> 77.0 % | 0.33 -> 0.66 |
   | `oracle3` (intensity feature) | 61.9 -> 74.7 % | 13.5 -> 59.0 % | 78.5 -> 78.5 % | 0.31 -> 0.65 |
   | `dp3`, the physical sheet's returns | 66.4 -> 72.6 % | 17.0 -> 47.9 % | 79.4 -> 79.4 % | 0.47 -> 0.56 |

   (281 reached cars count at moderate, 310 do not: the oracle weighs every car alike, and more than half of
   what it reaches are far, occluded or truncated cars the moderate AP ignores.) Two things keep this from
   the moderate AP: most of the new finds are cars that do not count, and a curtain return sits at the
   curtain point, up to 0.8 x the band from the surface (~0.5 m at 30 m with the original band), so boxes fit
   to returns are often loose: "loose boxes" (on a car at BEV IoU 0.1-0.5, false positives at IoU 0.5) rise by
   0.26 per frame for the DP model, more than the moderate cars it newly finds (0.07 per frame). With the
   intensity feature the oracle-trained model also adds false positives away from any object (0.05 -> 0.14 per
   frame): the shortcut of item 4.
7. **The return band is what limits the DP-trained model** (same `dp3` checkpoint, trained with the original
   band; only the evaluation's returns change): with the original band one oracle curtain gives -0.4 (R40
   +1.0, 3D@0.7 39.9 -> 34.7); with scene-point returns +2.3 (R40 +3.7); with the physical sheet **+2.8 (R40
   +4.0, 3D@0.7 39.9 -> 39.0, easy cars no longer lose)**, and the loose boxes rise by 0.09 per frame instead of
   0.26 (`evidence_dp3_oracle_physical.txt`). Trained with the physical sheet too (`dp3_phys`):
   62.3 -> 59.6 (-2.7; R40 -2.4; with DP curtains +2.1): the physical sheet returns even fewer points on cars
   during DP training, so the detector learns even less from them (one seed). The feature change does not carry over to DP training (`dp3_one`: +1.7 with DP
   curtains, -3.0 with oracle curtains): its training curtains rarely touch a car. Nor does training under the
   10 % noise preset (the claims study's `noise10_trained_s0`, which gains +3.1 from one DP curtain under
   noise): with oracle curtains +1.0 without noise, -0.5 with it
   (`runs/eval_noise10_trained_oracle_clean`, `runs/eval_noise10_trained_oracle`; `python -m lc_active.evaluate
   +experiment=synthetic_noise10 planner=oracle ckpt_path=results/claims_v2/runs/noise10_trained_s0/checkpoints/last.ckpt
   eval_curtains=3 callbacks=default [noise=null]`).
8. **Where the targets stand.** Target 1 (oracle-trained, +10 at R11): +9.9 ± 0.5 over two seeds of
   `oracle3_one` (+9.5 and +10.3), +9.7 at twice the budget: at the target, not above it within the spread.
   Target 2 (DP-trained, +5): not met; -0.4 with the paper's band, best +2.8 (R40 +4.0) with the physical
   sheet at evaluation. Every listed
   candidate cause was measured: feature channel (the shortcut; fixed by feature 1.0 for oracle training),
   training curtains, returned position and band (the limit), node spacing, voxelisation (ruled out),
   budget (ruled out), voxel size (ruled out: 0.05 m does worse). What would move target 2 is a DP-trained
   detector that sees returns on cars during training: its own curtains put 14 % of their returns there.
9. **Visibility-aware utility** (issue 13, `results/visibility.md`): on the raw focal-loss probabilities it
   changed no plan (every anchor near p = 0.015, entropy >= 0.07 bits, above the prior's 0.0077 bits). With
   Platt scaling fitted on the validation split (`calibration: {scale: 2.23, bias: 0.38}`, background entropy
   median 0.0020 bits) the floor binds: DP curtains reach 18.8 % of the cars the single beam missed instead of
   13.5 % (200 frames), and 3D AP@0.5 after 1 / 3 curtains is 64.8 / 63.2 instead of 63.6 / 61.0 (the
   `dp3 | dp visibility` rows above are the uncalibrated utility).
"""

COLUMNS = [(f"{m}@{t} {ap}", f"{metric}/moderate/iou{t}/{ap}") for ap in ("R11", "R40")
           for metric, m in (("3d", "3D"), ("bev", "BEV")) for t in ("0.5", "0.7")]


def timed_run(cmd: list[str], done: Path, log: Path) -> float:
    """Run ``cmd`` unless it finished before (``done`` and its wall-time file exist; a run that stopped
    half-way has checkpoints but no wall-time file, and is started again). Returns its wall time (s)."""
    wall_file = log.with_suffix(".wall_s")
    if done.exists() and wall_file.exists():
        return float(wall_file.read_text())
    log.parent.mkdir(parents=True, exist_ok=True)
    start = time.time()
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, cwd=ROOT).stdout.strip()
    dirty = subprocess.run(["git", "status", "--porcelain", "src", "conf"], capture_output=True, text=True, cwd=ROOT).stdout.strip()
    with open(log, "w") as f:
        f.write(shlex.join(cmd) + "\n")
        f.write(f"# code: commit {commit}{' + uncommitted changes in src/ or conf/' if dirty else ''}\n")
        f.flush()
        proc = subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT, env=job_env(), cwd=ROOT)
    if proc.returncode != 0:
        raise RuntimeError(f"{shlex.join(cmd)} failed (exit {proc.returncode}); see {log}")
    wall = time.time() - start
    wall_file.write_text(f"{wall:.1f}\n")
    print(f"done in {wall:.0f} s: {log.stem}", flush=True)
    return wall


def train_cmd(name: str, runs: Path, steps: int) -> list[str]:
    budget = [] if any(o.startswith("trainer.max_steps=") for o in TRAIN[name]) else [f"trainer.max_steps={steps}"]
    return [sys.executable, "-m", "lc_active.train", *TRAIN[name], *budget, "test=false", f"hydra.run.dir={runs / name}"]


def eval_cmd(name: str, runs: Path) -> list[str]:
    run, planner, k = EVALS[name]
    # evaluation curtains come from the planner named here: the training mixture's share is not carried over
    overrides = [o for o in TRAIN[run] if not o.startswith(("planner=", "trainer.max_steps=", "planner.oracle_fraction="))]
    # the planner group first, then the run's own planner settings (e.g. planner.n_nodes) on top of it
    overrides = [*EVAL_EXTRA.get(name, overrides[:1]), f"planner={planner}", *overrides[1:]]
    return [sys.executable, "-m", "lc_active.evaluate", *overrides, f"ckpt_path={runs / run / 'checkpoints' / 'last.ckpt'}",
            f"eval_curtains={k}", "callbacks=default", f"hydra.run.dir={runs / ('eval_' + name.replace('@', '_'))}"]


def test_frames(runs: Path) -> str:
    """Frames of the evaluated test split, as the sweep's table title states it."""
    for path in sorted(runs.glob("eval_*/sweep_test.md")):
        title = path.read_text().splitlines()[0]
        if "frames" in title:
            return title.split("(test, ")[-1].split(" frames")[0]
    return "?"


def counted_gt(runs: Path) -> str | None:
    """The counted GT per difficulty of the test split, as the sweep's table states it."""
    for path in sorted(runs.glob("eval_*/sweep_test.md")):
        for line in path.read_text().splitlines():
            if line.startswith("counted GT"):
                return line
    return None


def ap(runs: Path, name: str, k: int, key: str = "3d/moderate/iou0.5/R11") -> float | None:
    path = runs / f"eval_{name.replace('@', '_')}" / "sweep_test.csv"
    return read_sweep(path)[k][key] if path.exists() else None


def targets(runs: Path) -> list[str]:
    """The issue's two targets (3D AP@0.5, moderate, R11, gain of one oracle curtain over 0 curtains)."""
    lines = ["## Targets (3D AP@0.5, moderate, R11: one oracle curtain against none)", ""]
    oracle_trained = ("oracle3", "oracle3_one", "oracle3_one_seed1", "oracle3_one_long", "oracle3_one_phys", "oracle3_one_v05",
                      "mix3", "mix3_one")
    for name, need in (*((f"{n}@oracle", 10.0) for n in oracle_trained), ("dp3@oracle", 5.0), ("dp3_one@oracle", 5.0),
                       ("dp3@oracle_physical", 5.0), ("dp3_phys@oracle", 5.0)):
        a0, a1 = ap(runs, name, 0), ap(runs, name, 1)
        if a0 is None:
            lines.append(f"- {name}: not run")
            continue
        r0, r1 = ap(runs, name, 0, "3d/moderate/iou0.5/R40"), ap(runs, name, 1, "3d/moderate/iou0.5/R40")
        verdict = "met" if a1 - a0 >= need else "NOT met"
        lines.append(f"- model {name.split('@')[0]}, {name.split('@')[1].replace('_', ' ')} curtains: {a0:.1f} -> {a1:.1f} ({a1 - a0:+.1f}; target >= +{need:.0f}: "
                     f"**{verdict}**); R40 {r0:.1f} -> {r1:.1f} ({r1 - r0:+.1f})")
    gains = [ap(runs, n, 1) - ap(runs, n, 0) for n in ("oracle3_one@oracle", "oracle3_one_seed1@oracle") if ap(runs, n, 0) is not None]
    gains40 = [ap(runs, n, 1, "3d/moderate/iou0.5/R40") - ap(runs, n, 0, "3d/moderate/iou0.5/R40")
               for n in ("oracle3_one@oracle", "oracle3_one_seed1@oracle") if ap(runs, n, 0) is not None]
    if len(gains) == 2:
        (m, sd), (m40, sd40) = mean_std(gains), mean_std(gains40)
        lines.append(f"- model oracle3_one over seeds 0 and 1: {m:+.1f} ± {sd:.1f} (R40 {m40:+.1f} ± {sd40:.1f}); "
                     f"target >= +10: **{'met' if m >= 10 else 'NOT met'}** on the mean")
    return lines


def report(out: Path, runs: Path, steps: int, walls: dict[str, float], commands: dict[str, str], notes: str = INVESTIGATION) -> str:
    lines = ["# Regime: how much curtains can add, and whether the detector uses them", "",
             f"Generated by `python benchmarks/regime.py` on {platform.node()} ({platform.machine()}, 2 CPU cores), "
             f"{steps} training steps of batch 2 per model, one torch thread per job.", "",
             "Measurement (the paper's): KITTI Car, **moderate**, difficulty judged at native resolution (1242×375), "
             "detector range 70.4 m × ±40 m, the original simulator's curtain band, 11-point AP (R11) with R40 beside "
             f"it; the test split of the default synthetic data ({test_frames(runs)} frames; in data v2 a world the models never train on). "
             "AP in %.", ""]
    counts = counted_gt(runs)
    if counts:
        lines += [f"Test split, {counts}.", ""]
    lines += ["| model | curtains by | k | " + " | ".join(c for c, _ in COLUMNS) + " |", "|" + "---|" * (3 + len(COLUMNS))]
    for name, (run, _, k_max) in EVALS.items():
        by = name.split("@")[1].replace("_", " ") if k_max else "–"  # e.g. "dp visibility"
        path = runs / f"eval_{name.replace('@', '_')}" / "sweep_test.csv"
        if not path.exists():
            lines.append(f"| {run} | {by} | – | (not run) |")
            continue
        for k, row in enumerate(read_sweep(path)):
            lines.append(f"| {run} | {by} | {k} | " + " | ".join(f"{row[key]:.1f}" for _, key in COLUMNS) + " |")
    lines += ["", *targets(runs), ""]
    spacing = out / "node_spacing.txt"
    if spacing.exists():
        lines += ["## Node spacing versus return band (`python benchmarks/node_spacing.py`)", "",
                  "One oracle curtain per frame, no detector: the share of the cars a curtain on the graph can reach.", "",
                  "```", spacing.read_text().rstrip(), "```", ""]
    if notes:
        lines += [notes, ""]
    lines += ["", "Training wall time (s per step, including the validation sweeps and curtain generation; one run each, "
              "with as many other jobs on the 2 cores as the study ran at the time (up to 3 for the later runs), so "
              "compare step times with `benchmarks/training.py`, not here):", ""]
    lines += [f"- {name}: {walls[name] / steps:.3f} s/step ({walls[name] / 60:.1f} min)" for name in TRAIN if name in walls]
    lines += ["", "Commands (from the repository root):", "", "```"] + [commands[n] for n in commands] + ["```", ""]
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--steps", type=int, default=1500)
    parser.add_argument("--out", type=Path, default=ROOT / "results" / "regime")
    parser.add_argument("--only", nargs="*", help="only these runs / evaluations")
    parser.add_argument("--report-only", action="store_true")
    parser.add_argument("--notes", type=Path, help="a text file to print instead of the built-in investigation notes")
    args = parser.parse_args()
    runs = args.out / "runs"
    shown = runs.relative_to(ROOT) if runs.is_relative_to(ROOT) else runs
    commands = {n: shlex.join(["python", *train_cmd(n, shown, args.steps)[1:]]) for n in TRAIN}
    commands.update({n: shlex.join(["python", *eval_cmd(n, shown)[1:]]) for n in EVALS})
    walls: dict[str, float] = {}
    selected = lambda names: [n for n in names if not args.only or n in args.only]  # noqa: E731
    if not args.report_only:
        prepare_data({n: TRAIN[n] for n in selected(TRAIN)})
        with ThreadPoolExecutor(args.jobs) as pool:
            trains = {n: pool.submit(timed_run, train_cmd(n, runs, args.steps), runs / n / "checkpoints" / "last.ckpt",
                                     runs / f"{n}.log") for n in selected(TRAIN)}
            evals = []
            for n in selected(EVALS):
                run = EVALS[n][0]
                if run in trains:
                    trains[run].result()
                if (runs / run / "checkpoints" / "last.ckpt").exists():
                    evals.append(pool.submit(timed_run, eval_cmd(n, runs), runs / f"eval_{n.replace('@', '_')}" / "sweep_test.csv",
                                             runs / f"eval_{n.replace('@', '_')}.log"))
            for f in [*trains.values(), *evals]:
                f.result()
    for n in TRAIN:
        wall = runs / f"{n}.wall_s"
        if wall.exists():
            walls[n] = float(wall.read_text())
    notes = args.notes.read_text() if args.notes else INVESTIGATION
    text = report(args.out, runs, args.steps, walls, commands, notes)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "regime.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
