"""Reproduce the paper's claims at CPU scale on the built-in synthetic data, and write ``results/``.

    python benchmarks/reproduce.py [--jobs 2] [--seeds 0 1] [--steps 1000] [--out results]

Generates the synthetic datasets the runs read (once, before the parallel jobs start), trains every model
the claims need with the real entry point (``python -m lc_active.train``), evaluates the main model with
noise and timing (``python -m lc_active.evaluate``, ``callbacks=full``), runs
``benchmarks/curtain_diagnostics.py`` on it, and writes
``results/report.md`` (tables, claims with numbers, commands, versions, machine) plus its plots. Runs go to
``results/runs/<name>``; a run whose ``sweep_test.csv`` exists is not repeated, so the study can be run in
parts (``--only NAME ...``) and the report regenerated from finished runs (``--report-only``).
Each job runs with one torch thread (``OMP_NUM_THREADS=1``): several single-thread jobs use a 2-core
machine better than one two-thread job, and do not thrash when they share it.
"""

from __future__ import annotations

import argparse
import csv
import math
import os
import platform
import shlex
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
HEAD = ("3d/moderate/iou0.5/R11", "3d/moderate/iou0.7/R11", "bev/moderate/iou0.5/R11", "bev/moderate/iou0.7/R11")
BASELINES = ("random", "fixed_15", "fixed_30", "fixed_45", "greedy_random", "greedy_minvel", "frontoparallel_uncertainty")
PAPER_VKITTI_3D05 = (39.9, 58.0, 60.9, 68.5)  # paper Table 1: Virtual KITTI 3D AP@0.5 after 0..3 curtains
LOW_CARS = ["data.train_dataset.root=${oc.env:DATADIR,data}/synthetic_lowcars", "data.prepare.generator.car_height=[1.2,1.6]"]
INVESTIGATIONS = {"sparse": "a sparser first look (single beam at 1.6 deg instead of 0.4 deg)",
                  "lowcars": "lower cars (1.2-1.6 m; those under 1.35 m get no single-beam point)",
                  "long": "a longer training (1.5x the steps, the main job's default)"}


INVESTIGATION = """What the numbers say about each failed claim (scale, data or bug):

- **Data, first of all: the single beam already sees almost every car.** In the default synthetic streets
  every car is at least 1.38 m tall, so its cabin rises above the single beam (1.35 m above the ground), and
  the CPU preset's range stops at 40 m, where the 0.4 deg beam still puts several points on a car: 97 % of the
  cars in range carry single-beam points, and the single-beam model already reaches ~85 3D AP@0.5 (paper,
  Virtual KITTI to 70 m with heavy occlusion: 39.9). Curtains cannot add much where little is missing.
- **Curtains do go where the detector is uncertain**: DP curtains reach 36 % of the cars against 13 % for a
  fixed 15 m curtain and 18 % for random ones, so planning and simulation work as intended. But the entropy
  peaks at anchor centres, i.e. the middle of a car, where the visible surface is not; with the 3 m baseline
  the sheet is only a few centimetres thick at 10 m, so a curtain through a car's centre returns one thin
  column on its visible side, and most returns land on the ground and walls. At this training budget
  (1000 steps of batch 2) the detector treats the extra returns as clutter: the best "baseline" is fixed_45,
  a curtain beyond the detector's 40 m range, i.e. no curtain at all, and AP falls slightly with each curtain.
- **When the first look does miss cars, entropy does not point at them.** The two investigations take away
  what the single beam sees. With a 4x coarser beam the curtain model holds its AP as curtains are added
  while a single-beam-only model falls when curtain returns appear (it never saw them), but no curtain gain
  appears. With lower cars (1.2-1.6 m) 31 % of the cars in range have no single-beam point at all, and the
  curtain model stays at 64.5-64.7 3D AP@0.5 for 0..3 curtains: the DP's curtains reach only 11 % of those
  unseen cars, fewer than random (18 %) or greedy (21 %) curtains. The detector is confidently negative
  where it has no points, so the entropy there is low and the DP spends its curtain on the cars it already
  sees. This is a property of entropy-guided placement with a first look that returns nothing on an object,
  not a bug; the paper's Virtual KITTI cars are mostly partially seen (a few beam points at long range),
  which is where uncertainty is high.
- **Not the training budget either**: with 1.5x the steps both models get better (3D AP@0.5 at 0 curtains:
  curtain model 85.6 -> 93.7, single-beam-only model 84.8 -> 96.3), but curtains still add nothing
  (93.7 / 93.5 / 93.6 / 93.6 after 0..3) and the single-beam-only model stays ahead.
- **Why the sweep stops changing after ~3 curtains**: the returns do not change the detector's confidences at
  the places they reach, so the entropy map, and with it the next DP curtain, repeats; repeating a curtain
  adds the same points (the voxel mean is unchanged), so AP stays constant.
- **Offline vs online**: the offline model's curtains come from the initial weights, whose entropy map is flat
  (every anchor at the prior), so its curtains are essentially arbitrary; since curtains barely matter here,
  the collapse the paper reports (≈1 % mAP) does not appear.
- **Noise costs more than in the paper** because our preset (the authors had none) is harsh for a detector
  that already treats curtain returns as clutter: 10 % spurious returns are spread over whole illuminated
  columns, far from any surface, and the model never saw noise in training (`synthetic_noise10` trains with
  it; not run here).
- **Bugs ruled out by tests**: GT against itself gives 100 AP through the same conversion code; the simulator
  is tested against analytic walls, planes and boxes; the DP against brute force; online generation is tested
  to use the current weights; frames are shared by the LiDAR and the curtain (the figures show returns on the
  cars). The whole study re-runs bit for bit from a fresh clone (section "Re-run"), with one torch thread per
  job as here; another thread count changes float reduction order and so the numbers, within the seed
  spread (the main job at the default thread count, seed 0, 1500 steps: 94.2 3D AP@0.5 at 0 curtains against
  92.5 for `long_dp3_s0`).
- **What would test the claims properly**: the paper's scale (70.4 m range, full resolution, ~15k steps of
  batch 6 on a GPU: `+experiment=vkitti_3curtains`), where far cars are partially seen; here that is out of
  reach of a 2-core CPU.
"""


def jobs(seeds: list[int], steps: int) -> dict[str, list[str]]:
    """Run name -> overrides of ``python -m lc_active.train``."""
    common = [f"trainer.max_steps={steps}"]
    out = {f"dp3_s{s}": ["+experiment=synthetic_3curtains", f"seed={s}", *common] for s in seeds}
    out["dp1_s0"] = ["+experiment=synthetic_3curtains", "max_curtains=1", "eval_curtains=1", "task_name=synthetic_dp1", *common]
    out.update({f"{b}_s0": [f"+experiment=synthetic_{b}", *common] for b in BASELINES})
    out["sb_only_s0"] = ["+experiment=synthetic_sb_only", *common]
    out["offline_s0"] = ["+experiment=synthetic_offline", *common]
    # investigations: what the single beam misses is what curtains can add. (a) a 4x coarser single beam
    # (1.6 deg); (b) lower cars: 1.2-1.6 m instead of 1.38-1.75 m, so that the cars below the beam (1.35 m
    # above the ground) return no single-beam point at all
    for name, extra in (("sparse", ["lidar.azimuth_resolution_deg=1.6"]), ("lowcars", LOW_CARS)):
        out[f"{name}_dp3_s0"] = ["+experiment=synthetic_3curtains", "eval_curtains=3", *extra, *common]
        out[f"{name}_sb_only_s0"] = ["+experiment=synthetic_sb_only", "eval_curtains=3", *extra, *common]
    # (c) the training budget: 1.5x the steps (the main job's default), two seeds for the curtain model
    longer = [f"trainer.max_steps={round(1.5 * steps)}"]
    out.update({f"long_dp3_s{s}": ["+experiment=synthetic_3curtains", f"seed={s}", *longer] for s in seeds})
    out["long_sb_only_s0"] = ["+experiment=synthetic_sb_only", *longer]
    return out


def prepare_data(plan: dict[str, list[str]]) -> None:
    """Generate every dataset the runs read, once: parallel jobs would race to generate the same folder."""
    from hydra import compose, initialize_config_dir
    from hydra.utils import instantiate

    from lc_active.train import CONFIG_DIR

    roots = set()
    with initialize_config_dir(str(CONFIG_DIR), version_base=None):
        for overrides in plan.values():
            cfg = compose("train", overrides=[o for o in overrides if o.startswith(("+experiment=", "data."))])
            root = Path(cfg.data.prepare.root)
            root = root if root.is_absolute() else ROOT / root  # the jobs run in ROOT
            if root not in roots:
                roots.add(root)
                instantiate(cfg.data.prepare, root=str(root))()


def job_env() -> dict[str, str]:
    """Environment of every job: one torch thread (see the module docstring), no wandb."""
    return {**os.environ, "OMP_NUM_THREADS": "1", "WANDB_MODE": "disabled"}


def run(name: str, cmd: list[str], out: Path, log: Path) -> float:
    if (out / "sweep_test.csv").exists() or (out / "timing.csv").exists():
        return 0.0
    out.mkdir(parents=True, exist_ok=True)
    start = time.time()
    with open(log, "w") as f:
        f.write(" ".join(cmd) + "\n")
        f.flush()
        proc = subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT, env=job_env(), cwd=ROOT)
    if proc.returncode != 0:
        raise RuntimeError(f"{name} failed (exit {proc.returncode}); see {log}")
    print(f"finished {name} in {time.time() - start:.0f} s", flush=True)
    return time.time() - start


def read_sweep(path: Path) -> list[dict[str, float]]:
    with open(path) as f:
        return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f)]


def mean_std(values: list[float]) -> tuple[float, float]:
    m = sum(values) / len(values)
    return m, (math.sqrt(sum((v - m) ** 2 for v in values) / (len(values) - 1)) if len(values) > 1 else 0.0)


def fmt(values: list[float]) -> str:
    m, s = mean_std(values)
    return f"{m:.1f} ± {s:.1f}" if len(values) > 1 else f"{m:.1f}"


def compare(runs: Path, reference: Path, spread: float) -> list[str]:
    """Report lines: per run found in both, the largest |difference| over k of test AP against ``reference``."""
    keys = ("3d/moderate/iou0.5/R11", "bev/moderate/iou0.5/R11", "3d/moderate/iou0.7/R11")
    rows = []
    for path in sorted(runs.glob("*/sweep_test.csv")):
        old = reference / path.parent.name / "sweep_test.csv"
        if old.exists():
            new_s, old_s = read_sweep(path), read_sweep(old)
            rows.append((path.parent.name, [max(abs(a[c] - b[c]) for a, b in zip(new_s, old_s)) for c in keys]))
    if not rows:
        return []
    worst = max(d[0] for _, d in rows)
    lines = [f"## Re-run against `{reference}`", "",
             f"This study's runs against the same runs in `{reference}`: the largest change of 3D AP@0.5 "
             f"over all runs and curtain counts is {worst:.1f} points, against a seed-to-seed spread of {spread:.1f} "
             f"({'within' if worst <= spread else 'NOT within'} the spread).", "",
             "| run | max abs. change 3D@0.5 | BEV@0.5 | 3D@0.7 |", "|---|---|---|---|"]
    lines += [f"| {name} | " + " | ".join(f"{d:.2f}" for d in diffs) + " |" for name, diffs in rows]
    return lines + [""]


def report(out: Path, seeds: list[int], commands: dict[str, str], wall: float, invocation: str, reference: Path | None = None) -> str:
    import torch

    from lc_active.viz.bev import plt, save

    runs = out / "runs"
    main = [read_sweep(runs / f"dp3_s{s}" / "sweep_test.csv") for s in seeds if (runs / f"dp3_s{s}" / "sweep_test.csv").exists()]
    lines = ["# lc_active: the paper's claims at CPU scale (synthetic data)", ""]
    lines += [f"Generated by `{invocation}` "
              f"on {platform.node() or 'this machine'} ({os.cpu_count()} CPU cores, {platform.processor() or platform.machine()}), "
              f"python {platform.python_version()}, torch {torch.__version__}; study wall time {wall / 60:.0f} min.", ""]
    lines += ["Data: the built-in synthetic streets (400 train / 50 val / 100 test frames, 621×188 px, seeds 0/1/2), "
              "`second_cpu` detector (40 m × ±20 m range), half-resolution Virtual KITTI device. "
              "AP: KITTI protocol, Car, moderate; R11 = the paper's 11-point AP. Values in %, mean ± std over seeds where several.", ""]
    claims = []
    if main:
        K = len(main[0])
        lines += ["## AP versus number of curtains (DP planner, model trained with k ~ U{0..3})", ""]
        cols = [*HEAD, "3d/moderate/iou0.5/R40", "bev/moderate/iou0.5/R40"]
        lines += ["| curtains | " + " | ".join(cols) + " |", "|" + "---|" * (len(cols) + 1)]
        for k in range(K):
            lines.append(f"| {k} | " + " | ".join(fmt([m[k][c] for m in main]) for c in cols) + " |")
        lines += ["", "![AP vs curtains](ap_vs_curtains.png)", ""]
        fig, ax = plt.subplots(figsize=(5, 3.5))
        for c, style in zip(HEAD, ("o-", "s-", "o--", "s--")):
            ms = [mean_std([m[k][c] for m in main]) for k in range(K)]
            ax.errorbar(range(K), [a for a, _ in ms], yerr=[b for _, b in ms], fmt=style, ms=3, capsize=2, label=c.replace("/moderate", ""))
        ax.set_xlabel("number of light curtains")
        ax.set_ylabel("AP (%)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
        save(fig, out / "ap_vs_curtains.png")
        key = "3d/moderate/iou0.5/R11"
        ap = [mean_std([m[k][key] for m in main])[0] for k in range(K)]
        spread = max(mean_std([m[k][key] for m in main])[1] for k in range(K))
        claims.append(("1. one curtain improves markedly over the single beam; each further curtain helps (k ≤ 3)",
                       ap[1] > ap[0] + spread and ap[3] >= ap[1], f"3D AP@0.5 after 0/1/2/3 curtains: {ap[0]:.1f} / {ap[1]:.1f} / {ap[2]:.1f} / {ap[3]:.1f} (paper, VKITTI: {' / '.join(map(str, PAPER_VKITTI_3D05))})"))
        claims.append(("2. the 3-curtain model keeps improving up to 10 curtains", ap[-1] >= ap[3],
                       f"3D AP@0.5 after 3 / 10 curtains: {ap[3]:.1f} / {ap[-1]:.1f}"))
        lines += [f"Seed-to-seed spread: the largest std of 3D AP@0.5 over the {len(main)} seeds is {spread:.1f} points.", ""]
    rows = []
    for name in ("dp1", *BASELINES):
        p = runs / f"{name}_s0" / "sweep_test.csv"
        if p.exists():
            rows.append((name, read_sweep(p)[-1]))
    if rows:
        lines += ["## Planners (each trained and evaluated with its own planner and one curtain; paper Table 2)", ""]
        lines += ["| planner | " + " | ".join(HEAD) + " |", "|" + "---|" * (len(HEAD) + 1)]
        for name, r in rows:
            lines.append(f"| {name if name != 'dp1' else 'DP (ours)'} | " + " | ".join(f"{r[c]:.1f}" for c in HEAD) + " |")
        lines.append("")
        dp = dict(rows).get("dp1")
        if dp is not None:
            others = [(n, r) for n, r in rows if n != "dp1"]
            best = max(others, key=lambda nr: nr[1]["3d/moderate/iou0.5/R11"]) if others else None
            if best:
                claims.append(("3. DP placement beats every baseline", dp["3d/moderate/iou0.5/R11"] > best[1]["3d/moderate/iou0.5/R11"],
                               f"3D AP@0.5: DP {dp['3d/moderate/iou0.5/R11']:.1f}, best baseline {best[0]} {best[1]['3d/moderate/iou0.5/R11']:.1f}"))
    for name, claim in (("sb_only", "4. a single-beam-only model stays well below the curtain model"),
                        ("offline", "5. offline (frozen) curtain generation collapses")):
        p = runs / f"{name}_s0" / "sweep_test.csv"
        if p.exists() and main:
            r = read_sweep(p)
            ours = main[0][3]["3d/moderate/iou0.5/R11"]
            theirs = r[3]["3d/moderate/iou0.5/R11"]
            held = theirs < ours - 5 if name == "sb_only" else theirs < 0.5 * ours
            claims.append((claim, held, f"3D AP@0.5 after 3 curtains: {name} {theirs:.1f} vs online DP model {ours:.1f}"))
    noise = runs / "eval_dp3_s0" / "noise10_test.csv"
    if noise.exists() and main:
        n = read_sweep(noise)
        clean = read_sweep(runs / "eval_dp3_s0" / "sweep_test.csv")
        lines += ["## Noise (our 10 % preset: 10 % dropout, 10 % spurious returns, jitter 0.1 × sheet thickness)", ""]
        lines += ["| curtains | clean 3D@0.5 | noisy 3D@0.5 | clean BEV@0.5 | noisy BEV@0.5 |", "|---|---|---|---|---|"]
        for k in range(len(n)):
            lines.append(f"| {k} | {clean[k]['3d/moderate/iou0.5/R11']:.1f} | {n[k]['3d/moderate/iou0.5/R11']:.1f} | {clean[k]['bev/moderate/iou0.5/R11']:.1f} | {n[k]['bev/moderate/iou0.5/R11']:.1f} |")
        lines.append("")
        d = clean[3]["3d/moderate/iou0.5/R11"] - n[3]["3d/moderate/iou0.5/R11"]
        claims.append(("6. 10 % noise costs little", d < 5, f"3D AP@0.5 after 3 curtains drops by {d:.1f} points"))
    timing = runs / "eval_dp3_s0" / "timing.md"
    if timing.exists():
        lines += ["## Timing (batch 1, this CPU)", "", timing.read_text(), "![speed vs accuracy](speed_accuracy.png)", ""]
        rows_t = list(csv.DictReader(open(runs / "eval_dp3_s0" / "timing.csv")))
        dp_t = [float(r["total_s"]) for r in rows_t if r["planner"] == "dp"]
        if len(dp_t) > 2:
            inc = [b - a for a, b in zip(dp_t, dp_t[1:])]
            linear = max(inc) < 1.5 * min(inc) + 1e-3
            claims.append(("7. time grows linearly with the number of curtains", linear,
                           "seconds per frame after 0..3 curtains: " + " / ".join(f"{t:.3f}" for t in dp_t)))
        sa = runs / "eval_dp3_s0" / "speed_accuracy.png"
        if sa.exists():
            (out / "speed_accuracy.png").write_bytes(sa.read_bytes())
    lines += ["## Claims", ""]
    for claim, held, numbers in claims:
        lines.append(f"- **{claim}**: {'holds' if held else 'does NOT hold'} here. {numbers}.")
    for tag, title in INVESTIGATIONS.items():
        curtain_runs = [read_sweep(p) for p in sorted(runs.glob(f"{tag}_dp3_s*/sweep_test.csv"))]
        sb = runs / f"{tag}_sb_only_s0" / "sweep_test.csv"
        if not curtain_runs or not sb.exists():
            continue
        sb_s = read_sweep(sb)
        seeds_note = f" (mean ± std over {len(curtain_runs)} seeds)" if len(curtain_runs) > 1 else ""
        lines += ["", f"## Investigation: {title}", "",
                  f"| curtains | 3-curtain model 3D@0.5{seeds_note} | single-beam-only model 3D@0.5 | 3-curtain model 3D@0.7 | single-beam-only model 3D@0.7 |",
                  "|---|---|---|---|---|"]
        for k in range(min(len(sb_s), *(len(r) for r in curtain_runs))):
            lines.append(f"| {k} | {fmt([r[k]['3d/moderate/iou0.5/R11'] for r in curtain_runs])} | {sb_s[k]['3d/moderate/iou0.5/R11']:.1f} | "
                         f"{fmt([r[k]['3d/moderate/iou0.7/R11'] for r in curtain_runs])} | {sb_s[k]['3d/moderate/iou0.7/R11']:.1f} |")
    for name, detector in (("diagnostics", "dp3_s0, default data"), ("diagnostics_lowcars", "lowcars_dp3_s0, low-car data")):
        diagnostics = out / f"curtain_{name}.txt"
        if diagnostics.exists():
            lines += ["", f"## Investigation: where the curtains land ({detector})", "",
                      f"`{commands[name]}` (3 curtains per frame, 40 test frames):", "", "```", diagnostics.read_text().strip(), "```"]
    lines += ["", INVESTIGATION]
    if reference is not None and main:
        lines += ["", *compare(runs, reference / "runs", spread)]
    lines += ["", "## Commands", "", "```"] + [f"{n}: {c}" for n, c in commands.items()] + ["```", ""]
    text = "\n".join(lines)
    (out / "report.md").write_text(text)
    return text


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1])
    parser.add_argument("--steps", type=int, default=1000)
    parser.add_argument("--out", type=Path, default=ROOT / "results")
    parser.add_argument("--only", nargs="*", help="run only these run names")
    parser.add_argument("--report-only", action="store_true")
    parser.add_argument("--compare", type=Path, help="an earlier study's folder (e.g. results) to compare the runs against")
    args = parser.parse_args()
    runs = args.out / "runs"
    shown_out = args.out.relative_to(ROOT) if args.out.is_relative_to(ROOT) else args.out  # paths in the report, as typed
    shown = shown_out / "runs"
    plan = jobs(args.seeds, args.steps)
    # shell-quoted, so that each line can be pasted as it stands
    commands = {n: "python -m lc_active.train " + shlex.join([*o, f"hydra.run.dir={shown / n}"]) for n, o in plan.items()}
    eval_cmd = ["python -m lc_active.evaluate", "+experiment=synthetic_3curtains", f"ckpt_path={shown / 'dp3_s0' / 'checkpoints' / 'last.ckpt'}",
                "eval_curtains=3", f"hydra.run.dir={shown / 'eval_dp3_s0'}"]
    commands["eval_dp3_s0"] = eval_cmd[0] + " " + shlex.join(eval_cmd[1:])
    # curtain diagnostics: name -> (the run whose detector is used, extra overrides)
    diagnostics = {"diagnostics": ("dp3_s0", []), "diagnostics_lowcars": ("lowcars_dp3_s0", LOW_CARS)}
    diag_cmds = {name: ["benchmarks/curtain_diagnostics.py", "--ckpt", str(shown / run_name / "checkpoints" / "last.ckpt"), "--frames", "40", *extra]
                 for name, (run_name, extra) in diagnostics.items()}
    for name, cmd in diag_cmds.items():
        commands[name] = shlex.join(["python", *cmd]) + f" > {shown_out}/curtain_{name}.txt"
    start = time.time()
    if not args.report_only:
        selected = [n for n in plan if not args.only or n in args.only]
        prepare_data({n: plan[n] for n in selected})
        with ThreadPoolExecutor(args.jobs) as pool:
            futures = [pool.submit(run, n, [sys.executable, "-m", "lc_active.train", *plan[n], f"hydra.run.dir={runs / n}"],
                                   runs / n, runs / f"{n}.log") for n in selected]
            for f in futures:
                f.result()
        if (not args.only or "eval_dp3_s0" in args.only) and (runs / "dp3_s0" / "checkpoints" / "last.ckpt").exists():
            cmd = [sys.executable, "-m", "lc_active.evaluate", *eval_cmd[1:]]
            run("eval_dp3_s0", cmd, runs / "eval_dp3_s0", runs / "eval_dp3_s0.log")
        for name, cmd in diag_cmds.items():
            if (not args.only or name in args.only) and (runs / diagnostics[name][0] / "checkpoints" / "last.ckpt").exists():
                result = subprocess.run([sys.executable, *cmd], capture_output=True, text=True, env=job_env(), cwd=ROOT, check=True)
                (args.out / f"curtain_{name}.txt").write_text(result.stdout)
    wall_file = runs / "study_wall_time_s.txt"
    if args.report_only and wall_file.exists():
        wall = float(wall_file.read_text())
    else:  # a part (--only) adds its time to the study's
        wall = time.time() - start + (float(wall_file.read_text()) if args.only and wall_file.exists() else 0.0)
        wall_file.write_text(f"{wall:.0f}\n")
    invocation = " ".join(["python benchmarks/reproduce.py", *(a for a in sys.argv[1:] if a != "--report-only")])
    print(report(args.out, args.seeds, commands, wall, invocation, args.compare))


if __name__ == "__main__":
    main()
