"""The paper-claims study (``benchmarks/reproduce.py``), part 4: the report. Reads the finished runs, judges
every claim and target, and writes ``report.md`` and ``ap_vs_curtains.png``."""

from __future__ import annotations

import csv
import json
import os
import platform
import re
import shlex
from dataclasses import dataclass
from importlib.metadata import version
from pathlib import Path

from claims_plan import BASELINES, COLUMNS, ESTIMATE_MIN, KEY, KEY40, NOISE_COST, PAPER_VKITTI_3D05, ROOT, STUDIES, Job, Study
from claims_run import code_version, done  # noqa: F401
from claims_stats import Diff, IntervalDiff, diff, fmt, mean_std, oracle_fraction, read_sweep, rule, t_interval

# ----------------------------------------------------------------------------------------------- results
Group = dict[int, list[dict[str, float]]]  # seed -> sweep rows (k = 0..K)


def record(runs: Path, name: str) -> dict | None:
    path = ROOT / runs / f"{name}.run.json"
    return json.loads(path.read_text()) if path.exists() else None


def groups(jobs: dict[str, Job], runs: Path) -> dict[str, Group]:
    """Family -> seed -> sweep rows, for every finished run whose output is a sweep table."""
    out: dict[str, Group] = {}
    for j in jobs.values():
        out.setdefault(j.family, {})
        if j.output.endswith(".csv") and done(j, runs):
            out[j.family][j.seed] = read_sweep(ROOT / runs / j.output)
    return out


def at(group: Group, k: int, key: str) -> list[float]:
    """The values of ``key`` after ``k`` curtains over the seeds of ``group`` that have that many."""
    return [rows[k][key] for rows in group.values() if len(rows) > k]


def missed_reached(path: Path) -> tuple[int, int] | None:
    """``(reached, missed)`` of the DP row of a ``curtain_diagnostics.py`` printout: the cars without a single-beam
    point that a curtain reaches, of all such cars."""
    for line in path.read_text().splitlines():
        parts = line.split()
        if parts and parts[0] == "dp" and "/" in parts[-1]:
            reached, missed = parts[-1].split("/")
            return int(reached), int(missed)
    return None


def subset_ap(path: Path) -> dict[str, tuple[int, list[tuple[float, float]]]]:
    """``{"seen" | "missed": (moderate cars, [(R11, R40) after k = 0..3])}`` of the DP rows of a
    ``curtain_diagnostics.py`` printout: 3D AP@0.5 (moderate) on the cars the single beam saw, and on those in range
    it missed; ``{}`` if the printout has no such rows (the script before it measured them)."""
    out = {}
    for line in path.read_text().splitlines():
        parts = line.split()
        if len(parts) > 3 and parts[0] == "dp" and parts[1] in ("seen", "missed"):
            out[parts[1]] = (int(parts[2]), [(float(a), float(b)) for a, b in re.findall(r"(\d+\.\d+)\s*/\s*(\d+\.\d+)", line)])
    return out


def diagnostics(jobs: dict[str, Job], runs: Path, family: str) -> dict[int, tuple[int, int]]:
    found = {j.seed: missed_reached(ROOT / runs / j.output) for j in jobs.values() if j.family == family and done(j, runs)}
    return {s: r for s, r in found.items() if r is not None}


def timing_rows(jobs: dict[str, Job], runs: Path) -> list[dict[str, str]]:
    """The DP rows of the timing study (in the first main seed's noise evaluation), if it ran."""
    for j in jobs.values():
        path = ROOT / runs / j.name / "timing.csv"
        if j.family == "eval_noise" and done(j, runs) and path.exists():
            with open(path) as f:
                return [r for r in csv.DictReader(f) if r["planner"] == "dp"]
    return []


def label(key: str) -> str:
    """``3d/moderate/iou0.5/R11`` -> ``3D AP@0.5 (moderate, R11)``."""
    metric, difficulty, iou, ap = key.split("/")
    return f"{metric.upper()} AP@{iou[3:]} ({difficulty}, {ap})"


@dataclass(frozen=True)
class Verdict:
    title: str
    ok: bool | None  # None: not run yet
    numbers: str = ""
    provisional: bool = False

    def word(self, yes: str = "holds", no: str = "does NOT hold") -> str:
        if self.ok is None:
            return "not run yet"
        return (yes if self.ok else no) + (" (provisional: a side has one seed)" if self.provisional else "")


def series(group: Group, ks, key: str) -> str:
    return " / ".join(fmt(at(group, k, key)) for k in ks)


def common(a: dict, b: dict) -> tuple[dict, dict]:
    """Two per-seed dicts (sweep groups, diagnostics) restricted to the seeds they share, in one order (for
    differences paired over seeds)."""
    seeds = [s for s in a if s in b]
    return {s: a[s] for s in seeds}, {s: b[s] for s in seeds}


def step(main: Group, a: int, b: int, key: str) -> Diff | IntervalDiff | None:
    """AP after ``b`` curtains against ``a`` over the same seeds' models (``None`` while no run reaches ``b``)."""
    return diff(at(main, b, key), at(main, a, key), paired_seeds=True) if at(main, b, key) else None


def claim_planners(g: dict[str, Group], key: str, title: str) -> Verdict:
    dp = at(g["dp1"], 1, key)
    run = [b for b in BASELINES if at(g[b], 1, key)]
    if not dp or not run:
        return Verdict(title, None, f"{len(run)} of {len(BASELINES)} baselines run, DP (dp1) {'run' if dp else 'not run yet'}")
    diffs = {b: diff(dp, at(g[b], 1, key)) for b in run}
    numbers = f"{label(key)} after one curtain: DP {fmt(dp)}; DP − each baseline: " + "; ".join(
        f"{b} ({fmt(at(g[b], 1, key))}) {diffs[b]}" for b in run)
    if len(run) < len(BASELINES):
        return Verdict(title, None, numbers + f"; only {len(run)} of {len(BASELINES)} baselines run")
    return Verdict(title, all(d.gain for d in diffs.values()), numbers, any(d.provisional for d in diffs.values()))


def claim_offline(g: dict[str, Group], key: str, title: str) -> Verdict:
    """The offline model (curtains from frozen initial weights, tested with 3) below the main model after 3 curtains
    by a real margin and below half its AP (a collapse)."""
    ours, theirs = at(g["dp3"], 3, key), at(g["offline"], 3, key)
    if not ours or not theirs:
        return Verdict(title, None)
    d = diff(ours, theirs)
    ok = d.gain and mean_std(theirs)[0] < 0.5 * mean_std(ours)[0]
    return Verdict(title, ok, f"{label(key)} after 3 curtains: main model {fmt(ours)}, offline {fmt(theirs)}; main − offline {d}"
                   " (collapse = a real drop to below half the main model's AP)", d.provisional)


def claim_single_beam(g: dict[str, Group], key: str, title: str) -> Verdict:
    """The single-beam-only model on what it was trained for (0 curtains) below the main model after one DP curtain by
    a real margin: the paper's Table 1, row 2 against row 3, and the issue's target. The model meets curtains only
    out of its training distribution, so its AP after curtains is shown, never judged."""
    ours, ours3, theirs = at(g["dp3"], 1, key), at(g["dp3"], 3, key), at(g["sb_only"], 0, key)
    if not ours or not ours3 or not theirs:
        return Verdict(title, None)
    d = diff(ours, theirs)
    return Verdict(title, d.gain, f"{label(key)}: main model after 1 curtain {fmt(ours)}, sb_only at 0 curtains {fmt(theirs)}; "
                   f"main − sb_only {d}; after 3 curtains {fmt(ours3)}: {diff(ours3, theirs)} (sb_only after 3 DP curtains, "
                   f"which it never trained with: {fmt(at(g['sb_only'], 3, key))})", d.provisional)


def claim_noise(main: Group, noisy: Group, key: str, title: str, same_models: bool = False) -> Verdict:
    """``same_models``: ``noisy`` evaluates the main models' checkpoints (paired over their common seeds)."""
    if same_models:
        main, noisy = common(main, noisy)
    clean, n = at(main, 3, key), at(noisy, 3, key)
    if not clean or not n:
        return Verdict(title, None)
    d = diff(clean, n, paired_seeds=same_models)
    return Verdict(title, d.upper < NOISE_COST, f"{label(key)} after 3 curtains: clean {fmt(clean)}, noisy {fmt(n)}; drop {d} "
                   f"(little = {d.upper_what} of the drop under {NOISE_COST:.0f} points; margin {NOISE_COST - d.upper:+.1f})",
                   d.provisional)


def claims(g: dict[str, Group], timing: list[dict[str, str]], key: str) -> list[Verdict]:
    """The paper's seven claims, judged on ``key``."""
    main, out = g["dp3"], []
    t1 = "1. one curtain improves markedly over the single beam; each further curtain helps (k ≤ 3)"
    if len(at(main, 3, key)):
        d01, d13, d12, d23 = (step(main, a, b, key) for a, b in ((0, 1), (1, 3), (1, 2), (2, 3)))
        out.append(Verdict(t1, d01.gain and d13.gain and not d12.loss and not d23.loss,
                           f"{label(key)} after 0 / 1 / 2 / 3 curtains: {series(main, range(4), key)} (paper, VKITTI R11: "
                           f"{' / '.join(map(str, PAPER_VKITTI_3D05))}); 0→1 {d01}; 1→3 {d13}; 1→2 {d12}; 2→3 {d23} "
                           "(holds = 0→1 and 1→3 real gains, no step a real loss)", d01.provisional))
    else:
        out.append(Verdict(t1, None))
    t2 = "2. the 3-curtain model keeps improving up to 10 curtains"
    d = step(main, 3, 10, key)
    out.append(Verdict(t2, d.gain, f"{label(key)} after 3 / 10 curtains: {series(main, (3, 10), key)}; 3→10 {d}", d.provisional)
               if d else Verdict(t2, None))
    out.append(claim_planners(g, key, "3. DP placement beats every baseline (each trained and tested with its planner, one curtain)"))
    out.append(claim_single_beam(g, key, "4. a single-beam-only model stays below the curtain model"))
    out.append(claim_offline(g, key, "5. offline (frozen-weights) curtain generation collapses"))
    out.append(claim_noise(main, g["eval_noise"], key, "6a. 10 % noise costs little (main model evaluated under noise)", True))
    out.append(claim_noise(main, g["noise10_trained"], key, "6b. 10 % noise costs little (a model trained and tested under noise)"))
    t7 = "7. time grows linearly with the number of curtains"
    if len(timing) > 2:
        total = [float(r["total_s"]) for r in timing]
        inc = [b - a for a, b in zip(total, total[1:])]
        out.append(Verdict(t7, max(inc) < 1.5 * min(inc) + 1e-3, "seconds per frame (batch 1, 40 test frames, one run; ± 95 % "
                           "CI) after 0..3 curtains: " + " / ".join(f"{float(r['total_s']):.3f} ± {float(r['ci95_s']):.3f}" for r in timing)
                           + "; per added curtain " + " / ".join(f"{i:.3f}" for i in inc) + " (linear = largest step < 1.5 × smallest)"))
    else:
        out.append(Verdict(t7, None))
    return out


def targets(g: dict[str, Group], key: str) -> list[Verdict]:
    """The issue's targets, judged on ``key``."""
    main, out = g["dp3"], []
    t1 = "after one DP curtain, at least 10 points above 0 curtains (paper: +18.1)"
    d = step(main, 0, 1, key)
    out.append(Verdict(t1, d.delta >= 10, f"{series(main, (0, 1), key)}: 0→1 {d}; margin {d.delta - 10:+.1f}", d.provisional)
               if d else Verdict(t1, None))
    t2 = "3 curtains above 1 (a real difference)"
    d = step(main, 1, 3, key)
    out.append(Verdict(t2, d.gain, f"{series(main, (1, 3), key)}: 1→3 {d}", d.provisional) if d else Verdict(t2, None))
    out.append(claim_planners(g, key, "DP above every baseline by a real margin"))
    out.append(claim_single_beam(g, key, "the single-beam-only model at 0 curtains below the main model after one curtain"))
    dp_gain = d.delta if (d := step(main, 0, 1, key)) else None
    bounds = (("eval_oracle", "oracle curtains on the same (DP-trained) models"),
              ("oracle3", "the oracle-trained model with oracle curtains"),
              *((("eval_oracle_errors", "the error oracle's curtains on the same models"),) if "eval_oracle_errors" in g else ()))
    for family, what in bounds:
        title = f"DP gain ≥ half the oracle's one-curtain gain, against {what}"
        oracle = g[family]
        if dp_gain is None or not at(oracle, 1, key):
            out.append(Verdict(title, None))
            continue
        d = diff(at(oracle, 1, key), at(oracle, 0, key), paired_seeds=True)
        # a fraction of a gain within the spread says nothing: with several seeds the oracle's gain must be real
        frac = oracle_fraction(dp_gain, d.delta) if d.gain else None
        per_seed = [oracle_fraction(main[s][1][key] - main[s][0][key], oracle[s][1][key] - oracle[s][0][key])
                    for s in oracle if family == "eval_oracle" and s in main]
        seeds = ("; per seed " + ", ".join("undefined" if f is None else f"{f:.0%}" for f in per_seed)) if len(per_seed) > 1 else ""
        numbers = (f"DP gain {dp_gain:+.1f} (main model, 0→1 DP curtain), oracle gain {d}: "
                   + (f"DP recovers {frac:.0%} of the oracle gain after one curtain{seeds}" if frac is not None
                      else ("the oracle's curtains lose AP" if d.loss else "the oracle's gain is not real")
                      + ", so there is no gain to recover (undefined: NOT met)"))
        out.append(Verdict(title, frac is not None and frac >= 0.5, numbers, d.provisional))
    return out


# ----------------------------------------------------------------------------------------------- report
def md_table(header: list[str], rows: list[list[str]]) -> list[str]:
    return ["| " + " | ".join(header) + " |", "|" + "---|" * len(header), *("| " + " | ".join(r) + " |" for r in rows), ""]


def sweep_facts(runs: Path) -> tuple[str, str | None, set[int]]:
    """Test frames and counted GT (as the sweep tables state them), and the training steps of the weights."""
    frames, counted, steps = "?", None, set()
    for path in sorted((ROOT / runs).glob("*/sweep_test.md")):
        text = path.read_text()
        title = text.splitlines()[0]
        if "(test, " in title:
            frames = title.split("(test, ")[-1].split(" frames")[0]
        steps |= {int(m) for m in re.findall(r"step (\d+)", title)}
        counted = counted or next((line for line in text.splitlines() if line.startswith("counted GT")), None)
    return frames, counted, steps


RULE_TEXT = {
    "std2": "AP in %, mean ± std over seeds (sample std; a single value: one seed). **A difference is real only when it "
            "exceeds twice the larger std** of the two sides; with one seed the spread is unknown and a verdict is provisional.",
    "t95": "AP in %, mean over seeds [its 95 % Student-t interval] (a single value: one seed). **A difference is real only "
           "when its 95 % interval excludes zero**: paired over seeds for the same models measured two ways (a number of "
           "curtains against another, oracle curtains on the same checkpoints), Welch's interval for different models; "
           "with one seed on a side the interval is unknown and a verdict is provisional.",
}


def header(jobs: dict[str, Job], runs: Path, steps: int, command: str, at_once: int) -> list[str]:
    records = {n: r for n in jobs if (r := record(runs, n)) is not None and done(jobs[n], runs)}
    frames, counted, trained = sweep_facts(runs)
    lines = [f"Written by `{command}` (by any part of it, or with `--report-only`) from the finished runs in `{runs}`: "
             f"{len(records)} of {len(jobs)} done (section \"Runs\").", ""]
    if records:
        commits: dict[str, list[str]] = {}  # code version -> runs
        made_at: dict[str, set[str]] = {}  # code version -> commits
        per_script: dict[str, set[str]] = {}  # script -> the code versions of its runs
        for n, r in records.items():
            code_id = code_version(r["commit"], jobs[n].script) + (" + uncommitted changes" if r["uncommitted_changes"] else "")
            commits.setdefault(code_id, []).append(n)
            made_at.setdefault(code_id, set()).add(r["commit"][:10])
            per_script.setdefault(jobs[n].script, set()).add(code_id)
        hosts = sorted({f"{r['host']} ({r['cpus']} CPU cores)" for r in records.values()})
        torch = sorted({r["torch"] for r in records.values()})
        compute = sum(r["wall_s"] for r in records.values())
        consistent = (len({c.split("+")[0] for c in commits}) == 1 and all(len(v) == 1 for v in per_script.values())
                      and not any("uncommitted" in c for c in commits))
        all_commits = sorted(set().union(*made_at.values()))
        code = (f"src/, conf/ identical for every run, and each script identical for all its runs (commits "
                f"{', '.join(all_commits)}): one consistent set of runs" if consistent else
                "NOT one consistent set of runs: " + "; ".join(f"code {c} (commits {', '.join(sorted(made_at[c]))}): {', '.join(ns)}"
                                                               for c, ns in commits.items()))
        lines += [f"Runs on {', '.join(hosts)}, torch {', '.join(torch)}, one torch thread per job; code {code}. "
                  f"Compute so far {compute / 3600:.1f} h (sum of the runs' wall times; {jobs_at_once(at_once)}).", ""]
    else:
        lines += [f"No run has finished yet (this machine: {platform.node()}, {os.cpu_count()} CPU cores, torch {version('torch')}).", ""]
    budget = f"{steps} training steps of batch 2" if trained <= {steps} else f"NOT one budget: the weights are at steps {sorted(trained)}"
    lines += ["Measurement (as `results/regime.md`): KITTI Car, **moderate**, difficulty judged at native resolution (1242×375), "
              "detector range 70.4 m × ±40 m, the original simulator's curtain band, 11-point AP (R11) with R40 beside it; "
              "the held-out test world of the default synthetic data ("
              + (f"{frames} frames{'; ' + counted if counted else ''}" if counted else "its frames and counted cars are "
                 "stated here once a run has finished") + "); "
              f"{budget} per model. " + RULE_TEXT[rule()], ""]
    return lines


def k_table(sides: list[tuple[str, Group]], ks, keys=(KEY, KEY40)) -> list[str]:
    """Rows k, one column per (side, key); "Not run yet." while no side has a run."""
    if not any(group for _, group in sides):
        return ["Not run yet.", ""]
    head = ["curtains", *(f"{name} {c}".strip() for name, _ in sides for c, key in COLUMNS if key in keys)]
    rows = [[str(k), *(fmt(at(group, k, key)) for _, group in sides for c, key in COLUMNS if key in keys)] for k in ks]
    seeds = "; ".join(f"{name + ': ' if name else ''}{len(group) or 'not run yet'}" for name, group in sides)
    return [f"Seeds: {seeds}.", "", *md_table(head, rows)]


def plot(sides: list[tuple[str, Group]], path: Path) -> None:
    """3D AP@0.5 (R11, R40) against the number of DP curtains, mean ± std over seeds, one colour per side."""
    from lc_active.viz.bev import plt, save

    fig, ax = plt.subplots(figsize=(5.5, 3.8))
    for (name, group), colour in zip(sides, ("tab:blue", "tab:orange")):
        if not group:
            continue
        K = min(len(rows) for rows in group.values())
        for key, style in ((KEY, "o-"), (KEY40, "s--")):
            ms = [mean_std(at(group, k, key)) for k in range(K)]
            if rule() == "t95":  # the 95 % interval of the mean
                ms = [(i.mean, (i.high - i.mean) if i.known else None) for i in (t_interval(at(group, k, key)) for k in range(K))]
            ax.errorbar(range(K), [m for m, _ in ms], yerr=[s or 0.0 for _, s in ms], fmt=style, color=colour, ms=3, capsize=2,
                        label=f"{name}, {key.rsplit('/', 1)[-1]} ({len(group)} seeds)")
    ax.set_xlabel("number of light curtains (DP)")
    ax.set_ylabel("3D AP@0.5, moderate (%)")
    ax.set_title("main model, mean " + ("and 95 % interval" if rule() == "t95" else "± std") + " over seeds", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    save(fig, path)


def visibility_section(g: dict[str, Group], jobs: dict[str, Job], runs: Path) -> list[str]:
    lines = ["## Visibility-aware utility (calibrated) against entropy (the paper's), DP planner, 3 curtains", "",
             "Per main seed: Platt calibration fitted on the val split (`calib_dp3_s*`), then the same model's curtains "
             "planned on the visibility utility of the calibrated map (`+experiment=synthetic_visibility_calibrated`); "
             "entropy = the main model's own test sweep. Missed cars = GT cars in range without a single-beam point "
             "(`benchmarks/curtain_diagnostics.py`, 200 test frames).", ""]
    ent, vis = diagnostics(jobs, runs, "diag_entropy"), diagnostics(jobs, runs, "diag_visibility")

    def pct(found: dict[int, tuple[int, int]]) -> list[float]:
        return [100 * r / m for r, m in found.values() if m]

    def cell(found: dict[int, tuple[int, int]]) -> str:
        if not found:
            return "not run yet"
        return f"{fmt(pct(found))} % ({sum(r for r, _ in found.values())} / {sum(m for _, m in found.values())})"

    rows = [["entropy", cell(ent), *(fmt(at(g["dp3"], k, KEY)) + f" ({fmt(at(g['dp3'], k, KEY40))})" for k in range(4))],
            ["visibility, calibrated", cell(vis),
             *(fmt(at(g["eval_visibility"], k, KEY)) + f" ({fmt(at(g['eval_visibility'], k, KEY40))})" for k in range(4))]]
    lines += md_table(["utility", "missed cars reached", *(f"3D@0.5 R11 (R40), k = {k}" for k in range(4))], rows)
    if ent and vis:
        v, e = common(vis, ent)  # the same checkpoints: paired over their seeds
        lines.append(f"- missed cars reached, visibility − entropy: {diff(pct(v), pct(e), True)} points")
    vis, ent = common(g["eval_visibility"], g["dp3"])  # the same checkpoints: paired over their seeds
    for k in (1, 2, 3):
        a, b = at(vis, k, KEY), at(ent, k, KEY)
        if a and b:
            lines.append(f"- 3D AP@0.5 R11 after {k}, visibility − entropy: {diff(a, b, True)}; "
                         f"R40 {diff(at(vis, k, KEY40), at(ent, k, KEY40), True)}")
    return [*lines, "", *subset_section(jobs, runs)]


def subset_section(jobs: dict[str, Job], runs: Path) -> list[str]:
    """AP on the cars the single beam saw and on those it missed, per utility (the diagnostics runs)."""
    per = {fam: {j.seed: v for j in jobs.values() if j.family == fam and done(j, runs) and (v := subset_ap(ROOT / runs / j.output))}
           for fam in ("diag_entropy", "diag_visibility")}

    per["diag_entropy"], per["diag_visibility"] = common(per["diag_entropy"], per["diag_visibility"])  # paired over seeds

    def values(fam: str, subset: str, k: int, r: int) -> list[float]:
        return [v[subset][1][k][r] for v in per[fam].values() if subset in v and len(v[subset][1]) > k]

    def cars(subset: str) -> str:  # moderate cars in the subset, per seed (the same for both utilities)
        return "/".join(str(v[subset][0]) for v in per["diag_entropy"].values() if subset in v)

    lines = ["### AP on the cars the single beam saw, and on those it missed", "",
             "3D AP@0.5 moderate R11 (R40) of the same diagnostics runs (DP planner, 200 test frames): *seen* counts only the cars "
             "with a single-beam point, *missed* only the cars in range without one; every other car is ignored (KITTI's neutral "
             "class: a detection on it is neither a true nor a false positive).", ""]
    if not (per["diag_entropy"] and per["diag_visibility"]):
        return [*lines, "Not measured yet (`diag_dp3_s*` runs of `benchmarks/curtain_diagnostics.py` with the AP table).", ""]
    rows = [[f"{name}, {subset}", cars(subset), *(f"{fmt(values(fam, subset, k, 0))} ({fmt(values(fam, subset, k, 1))})" for k in range(4))]
            for subset in ("seen", "missed") for name, fam in (("entropy", "diag_entropy"), ("visibility, calibrated", "diag_visibility"))]
    lines += md_table(["utility, cars", "moderate cars (per seed)", *(f"k = {k}" for k in range(4))], rows)
    losses = []
    for subset in ("seen", "missed"):
        for k in (1, 2, 3):
            r11, r40 = (diff(values("diag_visibility", subset, k, r), values("diag_entropy", subset, k, r), True) for r in (0, 1))
            lines.append(f"- {subset} cars, after {k}, visibility − entropy: {r11}; R40 {r40}")
            losses += [f"{subset} cars after {k} ({name})" for name, d in (("R11", r11), ("R40", r40)) if d.loss]
    verdict = "real losses: " + ", ".join(losses) if losses else "no real loss on the seen or the missed cars after 1, 2 or 3 curtains (R11 and R40)"
    return [*lines, f"- Visibility against entropy: {verdict}.", ""]


def jobs_at_once(n: int) -> str:
    return "one job at a time" if n == 1 else f"{n} jobs at a time"


def runs_section(jobs: dict[str, Job], runs: Path, command: str, at_once: int) -> list[str]:
    """The runs table, and the remaining runs with their commands and an estimate: a family's mean wall time over
    its finished runs, or ``ESTIMATE_MIN`` before one has finished."""
    records = {j.name: r for j in jobs.values() if done(j, runs) and (r := record(runs, j.name))}
    by_family: dict[str, list[float]] = {}
    for name, r in records.items():
        by_family.setdefault(jobs[name].family, []).append(r["wall_s"] / 60)
    estimate = lambda f: round(sum(by_family[f]) / len(by_family[f]), 1) if f in by_family else ESTIMATE_MIN[f]  # noqa: E731
    rows, remaining = [], []
    for j in jobs.values():
        if (r := records.get(j.name)):
            rows.append([j.name, j.family, "done", f"{r['wall_s'] / 60:.1f}", r["commit"][:10]])
        else:
            rows.append([j.name, j.family, "not run yet", f"(est. {estimate(j.family):g})", "–"])
            remaining.append(j)
    lines = [f"## Runs ({len(jobs) - len(remaining)} of {len(jobs)} done)", "",
             "Wall time in minutes (for runs not done: the mean of their family's finished runs, or before one has "
             "finished an estimate from `results/regime.md`'s timings); each run's command is "
             "the first line of `runs/<name>.log`, its record `runs/<name>.run.json`.", ""]
    lines += md_table(["run", "family", "status", "wall (min)", "commit"], rows)
    if remaining:
        est = sum(estimate(j.family) for j in remaining)
        wall = f", {est / 60 / at_once:.1f} h with {at_once} jobs at a time" if at_once > 1 else " (one job at a time)"
        lines += [f"Remaining: {len(remaining)} runs, about {est / 60:.1f} h of compute{wall}. "
                  f"`{command}` runs them all (resuming); one part: `--only NAME ...` "
                  "(run names or families, e.g. `--only dp3`, `--only eval_oracle`). Their commands (SCALE/BIAS: what "
                  "`calib_dp3_s*` writes to `runs/calib_dp3_s*.calibration.json`):", "", "```"]
        lines += [shlex.join(j.argv()) + (f" > {runs / (j.name + '.txt')}" if j.stdout else "") for j in remaining]
        lines += ["```", ""]
    return lines


def compare(g: dict[str, Group], jobs: dict[str, Job], runs: Path, reference: Path) -> list[str]:
    """Per run finished in both studies: the largest |change| of 3D AP@0.5 R11 over k, against the main model's spread."""
    ref = groups(jobs, reference)
    rows = [(f"{fam}_s{s}", max(abs(a[KEY] - b[KEY]) for a, b in zip(rows, ref[fam][s])))
            for fam, group in g.items() for s, rows in group.items() if s in ref.get(fam, {})]
    stds = [s for k in range(4) if (s := mean_std(at(g["dp3"], k, KEY))[1] if at(g["dp3"], k, KEY) else None) is not None]
    if not rows:
        return [f"## Re-run against `{reference}`", "", "No run finished in both studies.", ""]
    worst, spread = max(d for _, d in rows), max(stds) if stds else None
    verdict = ("spread unknown" if spread is None else "within" if worst <= spread else "NOT within") + " the seed spread"
    # the printouts of the scripts (calibrations, diagnostics, BatchNorm passes), but for the lines that name paths
    same = [(j.name, printout(ROOT / runs / j.output) == theirs)
            for j in jobs.values() if j.stdout and done(j, runs) and (reference / j.output).exists()
            and (theirs := printout(reference / j.output))]  # a printout that only names paths has nothing to compare
    shown = reference.relative_to(ROOT) if reference.is_relative_to(ROOT) else reference
    return [f"## Re-run against `{shown}`", "",
            f"Largest change of 3D AP@0.5 R11 over the runs and curtain counts: {worst:.2f} points; the main model's largest std "
            f"over seeds: {'?' if spread is None else f'{spread:.2f}'} ({verdict}).", "",
            *md_table(["run", "largest change of 3D@0.5 R11"], [[n, f"{d:.2f}"] for n, d in rows]),
            *([f"Script printouts (calibrations, diagnostics; the lines naming paths left out) identical in both: "
               f"{sum(ok for _, ok in same)} of {len(same)}" + "".join(f"; differs: {n}" for n, ok in same if not ok) + ".", ""]
              if same else [])]


def printout(path: Path) -> list[str]:
    """A script's output without the lines that name the runs folder (they differ between two studies' folders)."""
    return [line for line in path.read_text().splitlines() if "runs/" not in line]


def planner_table(g: dict[str, Group]) -> list[str]:
    rows = []
    for fam in ("dp1", *BASELINES):
        group = g[fam]
        name = "DP (ours, dp1)" if fam == "dp1" else fam
        if not group:
            rows.append([name, "0", "not run yet", *[""] * (len(COLUMNS) - 1)])
            continue
        rows.append([name, str(len(group)), *(fmt(at(group, 1, key)) for _, key in COLUMNS)])
    return md_table(["planner", "seeds", *(c for c, _ in COLUMNS)], rows)


def verdict_lines(g: dict[str, Group], timing: list[dict[str, str]], level: str = "##") -> tuple[list[str], list[tuple]]:
    """The claims and the targets judged on ``g`` (R11, R40 below each), and the (R11, R40) verdict pairs."""
    r11, r40 = claims(g, timing, KEY), claims(g, timing, KEY40)
    lines = [f"{level} Claims (the paper's seven)", "", "Judged on 3D AP@0.5, moderate, R11 (the paper's metric); R40 below each.", ""]
    for a, b in zip(r11, r40):
        lines.append(f"- **{a.title}**: **{a.word()}**." + (f" {a.numbers}." if a.numbers else ""))
        if b.numbers and b.ok is not None and not a.title.startswith("7."):
            lines.append(f"  - R40: {b.word()}. {b.numbers}.")
    t11, t40 = targets(g, KEY), targets(g, KEY40)
    lines += ["", f"{level} Targets (the issue's; 3D AP@0.5, moderate, R11, R40 below each)", ""]
    for a, b in zip(t11, t40):
        lines.append(f"- **{a.title}**: **{a.word('met', 'NOT met')}**." + (f" {a.numbers}." if a.numbers else ""))
        if b.numbers and b.ok is not None:
            lines.append(f"  - R40: {b.word('met', 'NOT met')}. {b.numbers}.")
    return [*lines, ""], list(zip(r11 + t11, r40 + t40))


def population_section(g: dict[str, Group], timing: list[dict[str, str]]) -> list[str]:
    """The post-hoc BatchNorm study (``population_jobs``): the same tables and verdicts on the re-estimated models."""
    pop = {fam: g.get(f"popbn_{fam}", {}) for fam in g if not fam.startswith("popbn_")}
    lines = ["## With BatchNorm population statistics (post hoc)", "",
             "The same checkpoints, their BatchNorm running statistics replaced by population statistics of their own "
             "training inputs (`benchmarks/bn_population.py`: 400 training clouds, k ~ U{0..K} curtains planned by the "
             "checkpoint, batches of 16; the weights unchanged), evaluated again with the same planners and test frames. "
             "Why: training normalises each layer with the statistics of a 2-cloud batch whose curtain counts differ, and "
             "the running averages of those statistics mis-normalise clouds with several curtains at evaluation; see "
             "`results/bn_population.md`. The offline model is left out (its training curtains came from its initial "
             "weights); claim 7 (timing) is the main study's.", "",
             "### Main model: running against population statistics, DP curtains", ""]
    if pop["dp3"]:
        K = min(len(rows) for rows in pop["dp3"].values())
        lines += k_table([("running", g["dp3"]), ("population", pop["dp3"])], range(K))
    else:
        lines += ["Not run yet (`eval_bn_dp3_s*`).", ""]
    lines += ["### Planners, population statistics (one curtain)", "", *planner_table(pop),
              "### Oracle curtains, single beam only, noise: population statistics", "",
              *k_table([("main, DP", pop["dp3"]), ("main, oracle", pop["eval_oracle"]), ("sb_only", pop["sb_only"]),
                        ("main, evaluated under noise", pop["eval_noise"]), ("trained under noise", pop["noise10_trained"])],
                       range(4), (KEY,))]
    return lines + verdict_lines(pop, timing, "###")[0]


def report(out: Path, jobs: dict[str, Job], runs: Path, steps: int, command: str, reference: Path | None = None,
           study: Study = STUDIES["v2"]) -> str:
    g = groups(jobs, runs)
    timing = timing_rows(jobs, runs)
    main = g["dp3"]
    lines = [f"# The paper's claims in the new regime ({study.world}, seeds)", "", *header(jobs, runs, steps, command, study.jobs_at_once)]
    lines += ["## Main model: AP versus number of DP curtains (trained with k ~ U{0..3})", ""]
    if main:
        K = min(len(rows) for rows in main.values())
        lines += k_table([("", main)], range(K), [key for _, key in COLUMNS])
        sides = [("BatchNorm running statistics (as trained)", main), ("population statistics", g.get("popbn_dp3", {}))]
        plot(sides if study.posthoc_bn else [("DP curtains", main)], out / "ap_vs_curtains.png")
        lines += ["![AP vs curtains](ap_vs_curtains.png)", ""]
    else:
        lines += ["Not run yet (`dp3_s*`).", ""]
    lines += ["## Planners (each trained and tested with its own planner and one curtain; paper Table 2)", "", *planner_table(g)]
    sections = (("Single-beam-only model against the main model (DP curtains)", [("main", main), ("sb_only", g["sb_only"])]),
                ("Offline (frozen initial weights) against online curtain generation", [("online", main), ("offline", g["offline"])]),
                ("Noise (our 10 % preset: 10 % dropout, 10 % spurious returns, jitter 0.1 × sheet thickness)",
                 [("clean", main), ("evaluated under noise", g["eval_noise"]), ("trained under noise", g["noise10_trained"])]),
                ("Oracle curtains (ground truth) against DP curtains",
                 [("main, DP", main), ("main, oracle", g["eval_oracle"]), ("oracle-trained, oracle", g["oracle3"]),
                  *((("main, error oracle", g["eval_oracle_errors"]),) if study.error_oracle else ())]))
    for title, sides in sections:
        lines += [f"## {title}", "", *k_table(sides, range(4))]
    lines += visibility_section(g, jobs, runs)
    timing_md = next((ROOT / runs / j.name / "timing.md" for j in jobs.values() if j.family == "eval_noise"
                      and (ROOT / runs / j.name / "timing.md").exists() and done(j, runs)), None)
    if timing_md:
        lines += ["## Timing (batch 1, this CPU)", "", timing_md.read_text().strip(), ""]
    verdicts, pairs = verdict_lines(g, timing)
    lines += verdicts
    judged = [(a, b) for a, b in pairs if a.ok is not None and b.ok is not None]
    differ = [a.title for a, b in judged if a.ok != b.ok]
    if judged:
        lines += [f"R11 and R40 give the same verdict on {len(judged) - len(differ)} of the {len(judged)} claims and targets "
                  "judged so far" + (f"; they differ on: {'; '.join(differ)}." if differ else "."), ""]
    lines += [*(population_section(g, timing) if study.posthoc_bn else ()), *runs_section(jobs, runs, command, study.jobs_at_once)]
    if reference is not None:
        lines += compare(g, jobs, runs, reference / "runs")
    return "\n".join(lines) + "\n"


