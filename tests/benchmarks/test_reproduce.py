"""benchmarks/reproduce.py (and its parts claims_{plan,run,stats,report}.py), the paper-claims study: its statistics, its verdicts on a fake runs folder, its report
before anything ran, and that every command it would run composes (a config typo fails here, not after an hour)."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "benchmarks"))
import reproduce as R  # noqa: E402

# the header of a real sweep_test.csv (results/regime_v2/runs/eval_dp3_dp/sweep_test.csv)
HEADER = ("curtains,3d/easy/iou0.5/R11,3d/easy/iou0.5/R40,3d/easy/iou0.7/R11,3d/easy/iou0.7/R40,3d/hard/iou0.5/R11,"
          "3d/hard/iou0.5/R40,3d/hard/iou0.7/R11,3d/hard/iou0.7/R40,3d/moderate/iou0.5/R11,3d/moderate/iou0.5/R40,"
          "3d/moderate/iou0.7/R11,3d/moderate/iou0.7/R40,aos/easy/iou0.7/R11,aos/easy/iou0.7/R40,aos/hard/iou0.7/R11,"
          "aos/hard/iou0.7/R40,aos/moderate/iou0.7/R11,aos/moderate/iou0.7/R40,bbox/easy/iou0.7/R11,bbox/easy/iou0.7/R40,"
          "bbox/hard/iou0.7/R11,bbox/hard/iou0.7/R40,bbox/moderate/iou0.7/R11,bbox/moderate/iou0.7/R40,bev/easy/iou0.5/R11,"
          "bev/easy/iou0.5/R40,bev/easy/iou0.7/R11,bev/easy/iou0.7/R40,bev/hard/iou0.5/R11,bev/hard/iou0.5/R40,"
          "bev/hard/iou0.7/R11,bev/hard/iou0.7/R40,bev/moderate/iou0.5/R11,bev/moderate/iou0.5/R40,bev/moderate/iou0.7/R11,"
          "bev/moderate/iou0.7/R40").split(",")
SWEEP_MD = ("**sweep (test, 200 frames): checkpoint dp3_s0 step 1500, planner dp, noise none**\n\n| curtains |\n\n"
            "counted GT (2D heights at native resolution): easy 271, moderate 469, hard 762\n")


def test_mean_std_formatting():
    assert R.fmt([62.0, 63.0, 64.0]) == "63.0 ± 1.0"  # sample std
    assert R.fmt([62.46]) == "62.5"  # one seed: no std
    assert R.fmt([]) == "–"
    assert R.mean_std([1.0])[1] is None


def test_a_difference_is_real_only_beyond_twice_the_larger_std():
    # means 65 and 61, stds sqrt(2) = 1.41 and 1: |4| > 2.83
    d = R.diff([64.0, 66.0], [60.0, 61.0, 62.0])
    assert d.delta == pytest.approx(4.0) and d.spread == pytest.approx(2**0.5) and d.real and d.gain and not d.provisional
    # 2.5 < 2 * 1.41: not real, in either direction
    assert not R.diff([64.0, 66.0], [62.0, 63.0]).real and not R.diff([62.0, 63.0], [64.0, 66.0]).loss
    assert R.diff([62.0, 63.0], [58.0, 58.0]).gain  # the larger std is 0.71, not the 0 of the second side
    one = R.diff([64.0], [60.0])  # one seed each: spread unknown, verdict by the sign, provisional
    assert one.spread is None and one.provisional and one.gain and "spread unknown" in str(one)
    mixed = R.diff([64.0], [60.0, 62.0])  # the known std is a lower bound of the larger one
    assert mixed.spread == pytest.approx(2**0.5) and mixed.provisional and mixed.real
    assert "not real" in str(R.diff([64.0, 66.0], [62.0, 63.0])) and "real" in str(d)
    assert str(R.diff([1.0, 1.0], [1.0, 1.0])) == "+0.0 (2 × larger std = 0.0: no difference)"
    assert str(R.diff([1.0, 1.0], [1.0, 1.02])).endswith("not real, 0.0 short)")  # rounds to 0.0, never "-0.0"


@pytest.mark.parametrize("df, table", [(1, 12.7062), (2, 4.3027), (4, 2.7764), (10, 2.2281), (30, 2.0423), (1e7, 1.9600)])
def test_t_quantiles_match_the_printed_table(df, table):
    from claims_stats import t_cdf, t_quantile

    assert t_quantile(0.975, df) == pytest.approx(table, abs=1e-4)
    assert t_quantile(0.025, df) == pytest.approx(-table, abs=1e-4)
    assert t_cdf(0.0, df) == pytest.approx(0.5) and t_cdf(table, df) == pytest.approx(0.975, abs=1e-5)
    assert t_cdf(1.0, 1) == pytest.approx(0.75)  # Cauchy: 1/2 + atan(1)/pi


def test_t_intervals_by_hand():
    from claims_stats import paired, t_interval, welch

    # [1, 2, 3]: mean 2, s 1, half-width t(0.975, 2) / sqrt(3) = 4.3027 / 1.7321 = 2.4841
    i = t_interval([1.0, 2.0, 3.0])
    assert (i.mean, i.low, i.high) == pytest.approx((2.0, -0.4841, 4.4841), abs=1e-4) and not i.real
    assert str(i) == "2.0 [-0.5, 4.5]"
    # paired: the differences [2, 2.5, 3] -> mean 2.5, s 0.5, half 4.3027 * 0.5 / sqrt(3) = 1.2421: real
    d = paired([12.0, 13.5, 15.0], [10.0, 11.0, 12.0])
    assert (d.low, d.high) == pytest.approx((1.2579, 3.7421), abs=1e-4) and d.real and d.gain
    # Welch: var 10 / 5 = 2 and 0.5 / 5 = 0.1 -> se sqrt(2.1), df 2.1^2 / (2^2 / 4 + 0.1^2 / 4) = 4.399
    from claims_stats import t_quantile

    w = welch([1.0, 3.0, 5.0, 7.0, 9.0], [4.0, 5.0, 6.0, 5.0, 5.0])
    half = t_quantile(0.975, 2.1 ** 2 / (1.0 + 0.0025)) * 2.1 ** 0.5
    assert (w.mean, w.high) == pytest.approx((0.0, half)) and 3.85 < half < 3.9 and not w.real
    assert not t_interval([5.0]).known and "unknown" in str(welch([5.0], [1.0, 2.0]))
    with pytest.raises(ValueError, match="paired"):
        paired([1.0, 2.0], [1.0])


def test_oracle_fraction():
    assert R.oracle_fraction(3.0, 6.0) == 0.5
    assert R.oracle_fraction(-1.0, 4.0) == -0.25
    assert R.oracle_fraction(3.0, 0.0) is None and R.oracle_fraction(3.0, -1.0) is None  # nothing to recover


def write_sweep(path: Path, r11: list[float], r40: list[float] | None = None) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    rows = [",".join(HEADER)]
    for k, (a, b) in enumerate(zip(r11, r40 or r11)):
        values = {c: 40.0 for c in HEADER[1:]} | {R.KEY: a, R.KEY40: b, "bev/moderate/iou0.5/R11": a, "bev/moderate/iou0.5/R40": b}
        rows.append(",".join([str(k), *(f"{values[c]:.4f}" for c in HEADER[1:])]))
    path.write_text("\n".join(rows) + "\n")


def finish(runs: Path, job, commit: str = "a" * 40) -> None:
    record = {"wall_s": 600.0, "commit": commit, "uncommitted_changes": False, "host": "vm", "cpus": 2, "torch": "2", "python": "3"}
    (runs / f"{job.name}.run.json").write_text(json.dumps(record))


E = {0: -0.5, 1: 0.0, 2: 0.5}  # per-seed offsets: std 0.5 over three seeds, 0.35 over the first two


E5 = {0: -1.0, 1: -0.5, 2: 0.0, 3: 0.5, 4: 1.0}  # the v3 study's five seeds


def fake_study(runs: Path, study=None) -> dict:
    """Every run of the plan (v2's by default), finished, with hand-picked 3D AP@0.5 (moderate) values (see the tests)."""
    main_seeds, seeds, offset = ([0, 1, 2], [0, 1], E) if study is None else (list(study.main_seeds), list(study.seeds), E5)
    for s in main_seeds:
        (runs / f"calib_dp3_s{s}.calibration.json").parent.mkdir(parents=True, exist_ok=True)
        (runs / f"calib_dp3_s{s}.calibration.json").write_text('{"scale": 2.0, "bias": 0.3}')
    jobs = R.plan(runs, main_seeds, seeds, 1500) if study is None else R.plan(runs, main_seeds, seeds, 1500, study)
    base = {"eval_oracle_errors": [50, 66, 66, 66], "dp3": [50, 62, 63, 64, *[64.5] * 7], "dp1": [50, 62], **{b: [50, 58] for b in R.BASELINES}, "fixed_45": [50, 61.6],
            "sb_only": [52, 51, 50, 50], "offline": [55, 58, 59, 60], "eval_noise": [49, 59, 60, 61], "noise10_trained": [48, 55, 56, 57],
            "eval_oracle": [50, 70, 70, 70], "oracle3": [55, 54, 54, 54], "eval_visibility": [50, 63, 64, 65]}
    for j in jobs.values():
        family = j.family.removeprefix("popbn_")  # the post-hoc BatchNorm study: the same numbers, + 5 after curtains
        if family in base:
            r11 = [v + offset[j.seed] + (5 * (k > 0) if j.family.startswith("popbn_") else 0) for k, v in enumerate(base[family])]
            r40 = [v - 3 if k == 1 and family == "dp3" else v for k, v in enumerate(r11)]  # R40: one curtain adds only +9
            write_sweep(runs / j.output, r11, r40)
            if j.output.endswith("sweep_test.csv"):
                (runs / j.output).with_suffix(".md").write_text(SWEEP_MD)
        elif j.family == "bn_population":
            (runs / j.output).write_text("BatchNorm population statistics over 400 training clouds\n")
        elif j.family.startswith("diag"):
            reached = {"diag_entropy": 28, "diag_visibility": 39}[j.family] + j.seed
            seen = [60.0, 62.0, 61.0, 60.0] if j.family == "diag_entropy" else [60.0, 62.0, 61.0, 57.0]  # visibility: -3 after 3
            missed = [10.0 + 5 * k + (5 * k if j.family == "diag_visibility" else 0) + offset[j.seed] for k in range(4)]
            table = "".join(f"dp  {subset}  400  {' '.join(f'{v:8.1f} /{v - 1:5.1f}' for v in aps)}\n"
                            for subset, aps in (("seen", [v + offset[j.seed] for v in seen]), ("missed", missed)))
            (runs / j.output).write_text(f"200 test frames\nplanner  returns\ndp  838  14.1%  77.8%  45.2%  13.5%  {reached}/207\n\n"
                                         f"3D AP@0.5 ...\nplanner  cars  moderate  k=0\n{table}")
        finish(runs, j)
    timing = ["planner,curtains,total_s,ci95_s", *(f"dp,{k},{0.03 * (k + 1):.3f},0.001" for k in range(4)),
              *(f"random,{k},1.0,0.001" for k in range(4))]
    (runs / "eval_dp3_s0_noise" / "timing.csv").write_text("\n".join(timing) + "\n")
    return jobs


def test_claims_and_targets_on_a_fake_runs_folder(tmp_path, monkeypatch):
    runs = tmp_path / "runs"
    jobs = fake_study(runs)
    g = R.groups(jobs, runs)
    assert sorted(g["dp3"]) == [0, 1, 2] and sorted(g["dp1"]) == [0, 1] and sorted(g["oracle3"]) == [0]
    verdicts = R.claims(g, R.timing_rows(jobs, runs), R.KEY)
    # 1: 0->1 +12, 1->3 +2 (2 x 0.5 = 1: real); 2: 3->10 +0.5 (not real); 3: DP - fixed_45 = +0.4 < 2 x 0.35;
    # 4: 64 vs 50; 5: offline 60, a real drop but not below half; 6a: drop 3 < 5; 6b: drop 7; 7: +0.03 s per curtain
    assert [v.ok for v in verdicts] == [True, False, False, True, False, True, False, True]
    assert verdicts[6].provisional and not verdicts[3].provisional  # noise10_trained: one seed
    goals = R.targets(g, R.KEY)
    # +12 >= 10; 1->3 real; fixed_45 too close; sb_only below; DP +12 of the oracle's +20 = 60 % on the same models;
    # the oracle-trained model loses 1 with its curtain: nothing to recover (undefined: not met)
    assert [v.ok for v in goals] == [True, True, False, True, True, False]
    assert "DP recovers 60% of the oracle gain" in goals[4].numbers and "undefined" in goals[5].numbers
    assert R.targets(g, R.KEY40)[0].ok is False  # at R40 one curtain adds 9

    out = tmp_path
    text = R.report(out, jobs, runs, 1500, "python benchmarks/reproduce.py")
    main_part = text[:text.index("## With BatchNorm population statistics")]
    assert "one consistent set of runs" in text and "95 of 95 done" in text and "not run yet" not in main_part
    assert "200 frames; counted GT (2D heights at native resolution): easy 271, moderate 469, hard 762" in text
    assert "| 1 | 62.0 ± 0.5 | " in text  # the main table, mean ± std over the three seeds
    assert "they differ on: after one DP curtain, at least 10 points" in text
    assert "14.0 ± 0.5 % (87 / 621)" in text  # entropy: 28 + 29 + 30 of 3 x 207 missed cars
    # AP on the seen / missed cars: visibility loses 3 on the seen cars after 3 (> 2 x 0.5), gains 5 k on the missed
    assert "| visibility, calibrated, missed | 400/400/400 | 10.0 ± 0.5 (9.0 ± 0.5) | 20.0 ± 0.5 (19.0 ± 0.5) |" in text
    assert "- seen cars, after 3, visibility − entropy: -3.0 (2 × larger std = 1.0: real by 2.0)" in text
    assert "real losses: seen cars after 3 (R11), seen cars after 3 (R40)." in text
    assert (out / "ap_vs_curtains.png").exists()
    # the post-hoc BatchNorm study: its own verdicts; one curtain now adds 17 (R11) and 14 (R40): target 1 met at both
    pop = text[text.index("## With BatchNorm population statistics"):]
    assert "| 1 | 62.0 ± 0.5 | 59.0 ± 0.5 | 67.0 ± 0.5 | 64.0 ± 0.5 |" in pop  # running R11, R40; population R11, R40
    assert "- **after one DP curtain, at least 10 points above 0 curtains (paper: +18.1)**: **met**. 50.0 ± 0.5 / 67.0 ± 0.5" in pop
    assert "  - R40: met. 50.0 ± 0.5 / 64.0 ± 0.5" in pop
    assert "**5. offline (frozen-weights) curtain generation collapses**: **not run yet**" in pop  # left out on purpose

    # a re-run into another folder, compared with this one: one sweep changed by 0.25, one printout differs
    rerun = tmp_path / "rerun" / "runs"
    fake_study(rerun)
    write_sweep(rerun / jobs["dp1_s0"].output, [50.25, 62.0], [50.25, 62.0])
    (rerun / jobs["diag_dp3_s1_entropy"].output).write_text("other counts\n")
    text = R.report(tmp_path / "rerun", jobs, rerun, 1500, "python benchmarks/reproduce.py", runs.parent)
    assert "Largest change of 3D AP@0.5 R11 over the runs and curtain counts: 0.75 points" in text  # 50.25 vs 49.5 (seed 0)
    assert "| dp1_s0 | 0.75 |" in text and "| dp3_s0 | 0.00 |" in text
    n = sum(j.stdout for j in jobs.values())
    assert f"identical in both: {n - 1} of {n}; differs: diag_dp3_s1_entropy." in text

    monkeypatch.setattr(R.claims_report, "code_version", lambda commit, script="lc_active.train": commit[:1] + ("+d" if "diag" in script else ""))
    assert "one consistent set of runs" in R.report(out, jobs, runs, 1500, "python benchmarks/reproduce.py")
    finish(runs, jobs["dp3_s2"], commit="b" * 40)
    assert "NOT one consistent set of runs" in R.report(out, jobs, runs, 1500, "python benchmarks/reproduce.py")


def test_the_runs_section_estimates_what_is_left_from_the_finished_runs_of_its_family(tmp_path):
    runs = tmp_path / "runs"
    study = R.STUDIES["v5"]
    jobs = fake_study(runs, study)
    (runs / "dp1_s0.run.json").write_text((runs / "dp1_s0.run.json").read_text().replace("600.0", "240.0"))
    for name in ("dp1_s4", "random_s0", "random_s1", "random_s2"):  # left: one dp1 run, and a family not started
        (runs / f"{name}.run.json").unlink()
    text = R.report(tmp_path, jobs, runs, study.steps, "python benchmarks/reproduce.py --study v5", study=study)
    assert "| dp1_s4 | dp1 | not run yet | (est. 8.5) |" in text  # the mean of 4, 10, 10, 10 minutes
    assert "| random_s0 | random | not run yet | (est. 7) |" in text  # none finished: the table's estimate
    assert f"Remaining: 4 runs, about {(8.5 + 3 * 7) / 60:.1f} h of compute (one job at a time)." in text
    assert "sum of the runs' wall times; one job at a time)" in text
    v2 = R.report(tmp_path, fake_study(tmp_path / "v2"), tmp_path / "v2", 1500, "python benchmarks/reproduce.py")
    assert "sum of the runs' wall times; 2 jobs at a time)" in v2


@pytest.mark.parametrize("study, runs, verdicts", [("v2", 95, 2 * (8 + 6)), ("v3", 82, 8 + 7), ("v5", 82, 8 + 7)])
def test_report_only_on_an_empty_folder_lists_every_run_as_not_run_yet(tmp_path, study, runs, verdicts):
    proc = subprocess.run([sys.executable, "benchmarks/reproduce.py", "--study", study, "--report-only", "--out", str(tmp_path)],
                          cwd=ROOT, capture_output=True, text=True, env={"OMP_NUM_THREADS": "1", "PATH": ""})
    assert proc.returncode == 0, proc.stderr
    text = (tmp_path / "report.md").read_text()
    s = R.STUDIES[study]
    jobs = R.plan(tmp_path / "runs", list(s.main_seeds), list(s.seeds), s.steps, s)
    for name, job in jobs.items():
        assert f"| {name} | {job.family} | not run yet |" in text
        assert R.shlex.join(job.argv()) in text  # its command, to run it by hand
    assert f"0 of {runs} done" in text
    # every claim and every target (v2: in the main and the BatchNorm study; v3: the error oracle is a seventh target)
    assert text.count("**not run yet**") == verdicts
    assert not (tmp_path / "runs").exists()  # nothing was run


def test_every_command_composes(compose, tmp_path):
    runs = tmp_path / "runs"
    runs.mkdir()
    for s in R.MAIN_SEEDS:  # as the calibrations write them, so that the visibility runs carry numbers
        (runs / f"calib_dp3_s{s}.calibration.json").write_text('{"scale": 2.2283, "bias": 0.3761}')
    jobs = R.plan(runs, R.MAIN_SEEDS, R.SEEDS, R.STEPS)
    trainings = 3 + 2 * (1 + len(R.BASELINES) + 2) + 2
    assert len(jobs) == trainings + 6 * 3 + 2 * (trainings - 2) + 2 * 3  # + the BatchNorm study: all but offline
    for job in jobs.values():
        cfg = compose(list(job.composes), tmp_path, config_name=job.config)
        if job.script == "lc_active.train":
            assert cfg.seed == job.seed and cfg.trainer.max_steps == 1500 and cfg.test, job.name
            assert job.args[-1] == f"hydra.run.dir={runs / job.name}" and job.output == f"{job.name}/sweep_test.csv"
        if job.family in R.BASELINES:
            assert (cfg.planner_name, cfg.max_curtains, cfg.eval_curtains) == (job.family, 1, 1)
        expected = {"dp3": ("dp", 3, 10), "dp1": ("dp", 1, 1), "sb_only": ("dp", 0, 3), "offline": ("dp", 3, 3),
                    "noise10_trained": ("dp", 3, 3), "oracle3": ("oracle", 3, 3), "eval_oracle": ("oracle", 3, 3),
                    "eval_noise": ("dp", 3, 3), "eval_visibility": ("dp", 3, 3)}.get(job.family)
        if expected:
            assert (cfg.planner_name, cfg.max_curtains, cfg.eval_curtains) == expected, job.name
        assert cfg.generation == ("offline" if job.family == "offline" else "online")
        assert cfg.noise == ("paper10" if "+experiment=synthetic_noise10" in job.composes else None)
        if job.family == "eval_noise":
            assert "noise_sweep" in cfg.callbacks and ("timing" in cfg.callbacks) == (job.seed == R.MAIN_SEEDS[0])
        if job.script == "lc_active.evaluate" and not job.family.startswith("popbn_"):
            assert cfg.ckpt_path == str(runs / f"dp3_s{job.seed}" / "checkpoints" / "last.ckpt")
        if job.family.startswith("popbn_"):  # the same test sweep as its training, on the re-estimated checkpoint
            bn = jobs[job.needs[0]]
            trained = jobs[bn.needs[0]]
            assert cfg.ckpt_path == bn.args[bn.args.index("--out") + 1] == str(runs / trained.name / "checkpoints" / "population_bn.ckpt")
            train_cfg = compose(list(trained.composes), tmp_path, config_name="train")
            if job.family == f"popbn_{trained.family}":
                assert (cfg.planner_name, cfg.eval_curtains, cfg.noise) == (train_cfg.planner_name, train_cfg.eval_curtains, train_cfg.noise)
            assert cfg.max_curtains == train_cfg.max_curtains, job.name
        if job.family in ("eval_visibility", "diag_visibility"):
            assert cfg.utility == "visibility" and dict(cfg.calibration) == {"scale": 2.2283, "bias": 0.3761}
        if job.family.startswith("diag"):
            assert job.args[-2:] == ("--planners", "dp")  # --planners takes every word after it: the overrides go before
    assert {R.depth(j, jobs) for j in jobs.values()} == {0, 1, 2}
    assert R.depth(jobs["eval_dp3_s1_visibility"], jobs) == 2 and R.depth(jobs["calib_dp3_s1"], jobs) == 1


def test_the_v3_study_has_the_issues_seeds_the_error_oracle_and_no_post_hoc_batchnorm(compose, tmp_path):
    study = R.STUDIES["v3"]
    jobs = R.plan(tmp_path / "runs", list(study.main_seeds), list(study.seeds), R.STEPS, study)
    seeds = {}
    for j in jobs.values():
        seeds.setdefault(j.family, set()).add(j.seed)
    assert all(seeds[f] == {0, 1, 2, 3, 4} for f in ("dp3", "dp1", "sb_only", "oracle3", "eval_oracle", "eval_oracle_errors"))
    assert all(seeds[f] == {0, 1, 2} for f in (*R.BASELINES, "offline", "noise10_trained"))
    assert not any(f.startswith(("popbn_", "bn_")) for f in seeds)
    assert len(jobs) == 4 * 5 + (len(R.BASELINES) + 2) * 3 + 7 * 5
    for family in ("dp3", "sb_only", "eval_oracle_errors"):
        job = next(j for j in jobs.values() if j.family == family)
        cfg = compose(list(job.composes), tmp_path, config_name=job.config)
        assert cfg.bn_statistics == "frozen" and "bn_statistics=running" not in job.composes  # the default
        if family == "eval_oracle_errors":
            assert cfg.planner_name == "oracle_errors" and cfg.ckpt_path.endswith(f"dp3_s{job.seed}/checkpoints/last.ckpt")


def test_the_v5_study_is_the_v3_study_on_two_processes_at_twice_the_steps(compose, tmp_path):
    v3, v5 = R.STUDIES["v3"], R.STUDIES["v5"]
    three = R.plan(tmp_path / "runs", list(v3.main_seeds), list(v3.seeds), v3.steps, v3)
    five = R.plan(tmp_path / "runs", list(v5.main_seeds), list(v5.seeds), v5.steps, v5)
    assert list(three) == list(five) and (v3.steps, v5.steps) == (1500, 3000)
    for name, job in five.items():
        if job.script != "lc_active.train":
            assert job.args == three[name].args, name  # evaluations and probes as v3's, on the v5 study's checkpoints
            continue
        added = [w for w in job.composes if w not in three[name].composes]
        assert added == ["trainer=ddp_cpu", "data.batch_size=1", "trainer.max_steps=3000"], name
    for family in ("dp3", "random"):  # a family with the main experiment and one with its own
        job = next(j for j in five.values() if j.family == family)
        cfg = compose(list(job.composes), tmp_path, config_name="train")
        main_job = compose(["+experiment=synthetic_3curtains_2cpu"], tmp_path, config_name="train")
        assert (cfg.trainer.strategy, cfg.trainer.devices, cfg.data.batch_size, cfg.trainer.max_steps) == (
            main_job.trainer.strategy, main_job.trainer.devices, main_job.data.batch_size, main_job.trainer.max_steps)


def test_the_v3_report_judges_by_intervals(tmp_path):
    from claims_stats import use_rule

    study = R.STUDIES["v3"]
    runs = tmp_path / "runs"
    jobs = fake_study(runs, study)
    use_rule("t95")
    try:
        g = R.groups(jobs, runs)
        verdicts, goals = R.claims(g, R.timing_rows(jobs, runs), R.KEY), R.targets(g, R.KEY)
        text = R.report(tmp_path, jobs, runs, 1500, "python benchmarks/reproduce.py", None, study)
    finally:
        use_rule("std2")
    # 3: DP (dp1, 5 seeds: 62 + E5) - fixed_45 (3 seeds: 61.6 + E5[0..2]): +0.9, Welch's interval spans zero;
    # 4: main 64 + E5 against sb_only 50 + E5 after 3: real
    assert verdicts[2].ok is False and "Welch" in verdicts[2].numbers and verdicts[3].ok is True
    # the error oracle's +16 after one curtain on the same models: the DP's +12 is 75 % of it
    assert goals[-1].ok is True and "error oracle" in goals[-1].title and "DP recovers 75% of the oracle gain" in goals[-1].numbers
    assert f"{len(jobs)} of {len(jobs)} done" in text and "its 95 % Student-t interval" in text
    assert "With BatchNorm population statistics" not in text and "main, error oracle" in text
    assert "64.5 [63.5, 65.5]" in text  # the main model after 10 curtains: 64.5 + E5, t(0.975, 4) * 0.79 / sqrt(5) = 0.98


def test_the_single_beam_only_model_is_judged_on_the_single_beam_it_was_trained_for():
    from claims_stats import use_rule

    def group(aps_by_seed):  # seed -> 3D AP@0.5 R11 after 0, 1, ... curtains
        return {s: [{R.KEY: v} for v in aps] for s, aps in enumerate(aps_by_seed)}

    # the main model gains ~2 with its first curtain; sb_only at 0 curtains is level with it, and collapses only
    # after DP curtains it never trained with (which must not count for it: the paper's row 2 is single beam only)
    g = {"dp3": group([[29, 31, 31, 31.5], [30, 32, 32, 32.5], [28, 30, 30, 30.5]]),
         "sb_only": group([[31, 25, 23, 22], [30, 24, 22, 21], [32, 26, 24, 23]])}
    use_rule("t95")
    try:
        v = R.claim_single_beam(g, R.KEY, "4")
        g["sb_only"] = group([[25, 20, 19, 18], [26, 21, 20, 19], [24, 19, 18, 17]])  # now 6 below after one curtain
        below = R.claim_single_beam(g, R.KEY, "4")
    finally:
        use_rule("std2")
    assert v.ok is False and "sb_only at 0 curtains 31.0" in v.numbers and "+0.0" in v.numbers.split("main − sb_only ")[1]
    assert below.ok is True


def test_noise_costs_little_only_when_the_whole_interval_of_the_drop_is_below_the_bar():
    from claims_stats import use_rule

    def group(after_3):  # seed -> 3D AP@0.5 R11 after 0..3 curtains (only the last is judged)
        return {s: [{R.KEY: 0.0}] * 3 + [{R.KEY: v}] for s, v in enumerate(after_3)}

    clean = group([31, 32, 30])  # mean 31, sd 1
    # mean 28 (drop 3 < 5), sd sqrt(13): Welch standard error sqrt(1/3 + 13/3) = 2.16 on df 2.31, so the upper
    # bound lies between 3 + t(0.975; 3) * 2.16 = 9.9 and 3 + t(0.975; 2) * 2.16 = 12.3
    wide = group([29, 31, 24])
    tight = group([29.5, 30.5, 28.5])  # mean 29.5 (drop 1.5), sd 1: Welch half-width 2.776 * sqrt(2/3) = 2.27
    use_rule("t95")
    try:
        v_wide, v_tight = (R.claim_noise(clean, n, R.KEY, "6b") for n in (wide, tight))
    finally:
        use_rule("std2")
    high = float(v_wide.numbers.split("drop +3.0 (95 % interval [")[1].split(",")[1].split("]")[0])
    assert v_wide.ok is False and 9.9 < high < 12.3
    assert v_tight.ok is True and "+3.8]" in v_tight.numbers and "margin +1.2" in v_tight.numbers
    assert R.claim_noise(clean, wide, R.KEY, "6b").ok is True  # the v2 rule (std2) judges the mean drop


def test_execute_runs_in_waves_resumes_and_skips_what_lacks_its_inputs(tmp_path, monkeypatch):
    runs = tmp_path / "runs"
    ran = []

    def fake_run(job, runs_):  # what a successful run leaves behind
        ran.append((job.name, job.args))
        out = runs_ / job.output
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text('{"scale": 2.5, "bias": -0.5}' if job.family == "calib" else "")
        finish(runs_, job)
        return 1.0

    monkeypatch.setattr(R.claims_run, "run_job", fake_run)
    monkeypatch.setattr(R.claims_run, "prepare_data", lambda plan: None)
    make_plan = lambda: R.plan(runs, [0, 1], [0], 10)  # noqa: E731
    selected = {"eval_dp3_s0_visibility", "calib_dp3_s0", "dp3_s0", "eval_dp3_s1_oracle"}
    assert R.execute(selected, runs, make_plan, 1) == []
    # trainings first, then what reads a checkpoint, then what reads a calibration; dp3_s1 was not selected
    assert [name for name, _ in ran] == ["dp3_s0", "calib_dp3_s0", "eval_dp3_s0_visibility"]
    assert "calibration.scale=2.5" in ran[-1][1] and "calibration.bias=-0.5" in ran[-1][1]
    ran.clear()
    assert R.execute(selected, runs, make_plan, 1) == [] and ran == []  # all done: nothing repeats


def test_code_version_ignores_commits_outside_the_code_that_computes_numbers(tmp_path, monkeypatch):
    def commit(path: str, text: str) -> str:
        (tmp_path / path).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / path).write_text(text)
        subprocess.run(["git", "add", "-A"], cwd=tmp_path, check=True)
        subprocess.run(["git", "-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", path], cwd=tmp_path, check=True)
        return subprocess.run(["git", "rev-parse", "HEAD"], cwd=tmp_path, capture_output=True, text=True).stdout.strip()

    subprocess.run(["git", "init", "-q"], cwd=tmp_path, check=True)
    monkeypatch.setattr(R.claims_run, "ROOT", tmp_path)
    for path in ("src/a.py", "conf/a.yaml", *R.SCRIPTS):
        first = commit(path, "x")
    readme = commit("README.md", "results")  # documentation and results only
    driver = commit(R.SCRIPTS[0], "report code")  # the driver itself
    changed = commit("src/a.py", "y")  # the code that computes numbers
    assert R.code_version(first) == R.code_version(readme) == R.code_version(driver) != R.code_version(changed)
    diag = "benchmarks/curtain_diagnostics.py"
    script = commit(diag, "a new table")  # one script: its runs change, the trainings' do not
    assert R.code_version(script) == R.code_version(changed) and R.code_version(script, diag) != R.code_version(changed, diag)
    assert R.code_version(script, diag).split("+")[0] == R.code_version(script)
    config = commit("conf/a.yaml", "y")  # conf/ counts as much as src/
    assert R.code_version(config) != R.code_version(script)
