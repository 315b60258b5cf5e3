"""The schedule of the ground-truth share of training curtains (``lc_active.callbacks.oracle_schedule``): by hand, and
in a real Lightning fit, where every curtain of a step is planned with that step's share."""

import pytest
import torch

from lc_active.callbacks.oracle_schedule import OracleFractionSchedule
from lc_active.train import build


def test_the_share_falls_linearly_from_the_planners_to_the_final_one():
    schedule = OracleFractionSchedule(final_fraction=0.0)
    schedule.start_fraction = 1.0
    assert [schedule.fraction(s, 5) for s in range(5)] == [1.0, 0.75, 0.5, 0.25, 0.0]
    assert schedule.fraction(7, 5) == 0.0  # past the end: the final share
    schedule.start_fraction, schedule.final_fraction = 0.2, 0.6
    assert schedule.fraction(2, 3) == pytest.approx(0.6) and schedule.fraction(1, 3) == pytest.approx(0.4)
    with pytest.raises(ValueError, match=r"\[0, 1\]"):
        OracleFractionSchedule(final_fraction=1.5)


def record_shares(datamodule, trainer) -> list[tuple[int, float]]:
    """``(global_step, oracle_fraction)`` at every later call of the loop's planner (filled in as it plans)."""
    planner, calls = datamodule.loop.planner, []
    plan = planner.plan

    def recording_plan(*args, **kwargs):
        calls.append((trainer.global_step, planner.oracle_fraction))
        return plan(*args, **kwargs)

    planner.plan = recording_plan
    return calls


def fit_recording_shares(compose, smoke_data, tmp_path, *overrides):
    """Fit 5 steps; returns ``(global_step, oracle_fraction)`` at every call of the training planner."""
    cfg = compose(["+experiment=smoke", f"data.train_dataset.root={smoke_data}", "threads=1", "trainer.max_steps=5",
                   "bn_statistics=running", "trainer.enable_progress_bar=false", "~callbacks.val_sweep",
                   "trainer.limit_val_batches=0", "test=false", *overrides], tmp_path)
    datamodule, module, trainer = build(cfg)
    calls = record_shares(datamodule, trainer)
    trainer.fit(module, datamodule=datamodule)
    return calls


def test_every_curtain_of_a_training_step_is_planned_with_that_steps_share(compose, smoke_data, tmp_path):
    calls = fit_recording_shares(compose, smoke_data, tmp_path, "planner=oracle", "planner.oracle_fraction=1.0",
                                 "oracle_final_fraction=0.0", "max_curtains=3")
    assert calls, "no training curtain was planned"
    assert all(share == pytest.approx(1.0 - step / 4) for step, share in calls), calls
    assert len({step for step, _ in calls}) >= 3  # curtains on several steps, each at its own share


def test_a_scheduled_model_is_evaluated_with_the_final_share(compose, smoke_data, tmp_path):
    schedule = ["planner=oracle", "planner.oracle_fraction=1.0", "oracle_final_fraction=0.0"]
    fit_recording_shares(compose, smoke_data, tmp_path / "fit", *schedule)
    cfg = compose(["+experiment=smoke", f"data.train_dataset.root={smoke_data}", "threads=1", *schedule, "callbacks=default",
                   f"ckpt_path={tmp_path / 'fit' / 'checkpoints' / 'last.ckpt'}", "eval_curtains=2",
                   "trainer.enable_progress_bar=false"], tmp_path / "eval", config_name="evaluate")
    datamodule, module, trainer = build(cfg)  # as lc_active.evaluate does, with the planner's calls recorded
    calls = record_shares(datamodule, trainer)
    with pytest.warns(UserWarning, match="not for the planner's configured 1.0.*oracle_final_fraction=null"):
        trainer.test(module, datamodule=datamodule, ckpt_path=cfg.ckpt_path)
    assert calls and all(share == 0.0 for _, share in calls)  # not the configured 1.0: the DP's curtains


def test_without_a_final_share_the_planners_share_stays(compose, smoke_data, tmp_path):
    calls = fit_recording_shares(compose, smoke_data, tmp_path, "planner=oracle", "planner.oracle_fraction=0.5")
    assert calls and all(share == 0.5 for _, share in calls)


def test_a_schedule_with_a_planner_that_places_no_ground_truth_curtain_says_what_to_use(compose, smoke_data, tmp_path):
    with pytest.raises(ValueError, match="planner=oracle"):
        fit_recording_shares(compose, smoke_data, tmp_path, "planner=dp", "oracle_final_fraction=0.0")


def test_a_baseline_on_the_schedule_is_tested_with_its_own_curtains(compose, smoke_data, tmp_path):
    """+planner@planner.fallback=fixed_15: after the schedule every test curtain is the fallback's (frontoparallel at a
    planar depth of 15 m), and the sweep's title says which planner placed them."""
    schedule = ["planner=oracle", "planner.oracle_fraction=1.0", "oracle_final_fraction=0.0", "+planner@planner.fallback=fixed_15"]
    fit_recording_shares(compose, smoke_data, tmp_path / "fit", *schedule)
    cfg = compose(["+experiment=smoke", f"data.train_dataset.root={smoke_data}", "threads=1", *schedule, "callbacks=default",
                   f"ckpt_path={tmp_path / 'fit' / 'checkpoints' / 'last.ckpt'}", "eval_curtains=1",
                   "trainer.enable_progress_bar=false"], tmp_path / "eval", config_name="evaluate")
    datamodule, module, trainer = build(cfg)
    planner, depths = datamodule.loop.planner, []
    plan = planner.plan

    def recording_plan(*args, **kwargs):
        out = plan(*args, **kwargs)
        depths.append(out.profile[..., 1])
        return out

    planner.plan = recording_plan
    trainer.test(module, datamodule=datamodule, ckpt_path=cfg.ckpt_path)
    z = torch.cat([d.flatten() for d in depths])
    assert depths and bool((z[~z.isnan()] == 15.0).all())
    title = (tmp_path / "eval" / "sweep_test.md").read_text().splitlines()[0]
    assert "planner oracle (ground-truth share 0.00, the rest by FixedDepthPlanner at 15 m)" in title, title
