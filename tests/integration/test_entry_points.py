"""The commands as a user runs them: one-line errors, no run folder after a failed start, --help, evaluation
folders and titles, and SIGTERM / Ctrl-C (real signals, real subprocesses where timing allows)."""

import os
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import lightning as L
import pytest
import torch

from lc_active.callbacks.labels import checkpoint_run, checkpoint_step, evaluation_name, noise_label, run_name
from lc_active.cli import RunGuard, run_entry_point
from lc_active.evaluate import evaluate
from lc_active.sensors.noise import CurtainNoise
from lc_active.train import CONFIG_DIR, train

EXPERIMENTS = sorted(p.stem for p in (Path(CONFIG_DIR) / "experiment").glob("*.yaml"))


def cli(module, *args, cwd, env=None, timeout=180):
    env = {**os.environ, "OMP_NUM_THREADS": "1", "WANDB_MODE": "disabled", "PYTHONUNBUFFERED": "1",
           "LC_ACTIVE_CACHE": str(cwd / "cache"), **(env or {})}  # fmt: skip
    return subprocess.run([sys.executable, "-m", module, *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)


def last_line(text):
    return [ln for ln in text.splitlines() if ln.strip()][-1]


@pytest.fixture
def smoke_ckpt(tmp_path_factory, smoke_data, compose):
    """A checkpoint of the smoke experiment (4 steps): <tmp>/smoke_run/checkpoints/last.ckpt."""
    out = tmp_path_factory.mktemp("runs") / "smoke_run"
    train(compose(["+experiment=smoke", f"data.train_dataset.root={smoke_data}", "test=false", "threads=1"], out))
    return out / "checkpoints" / "last.ckpt"


# ------------------------------------------------------------------------------------------------ --help


@pytest.mark.parametrize("module,what", [("lc_active.train", "train the active light-curtain detector"),
                                         ("lc_active.evaluate", "evaluate a trained checkpoint")])  # fmt: skip
def test_help_says_what_the_command_does_and_lists_every_experiment(module, what, tmp_path):
    r = cli(module, "--help", cwd=tmp_path)
    assert r.returncode == 0
    assert r.stdout.startswith(f"{module}: {what}")
    experiments = next(ln for ln in r.stdout.splitlines() if ln.startswith("experiment: "))
    assert experiments.removeprefix("experiment: ").split(", ") == EXPERIMENTS
    assert "Powered by Hydra" not in r.stdout and not (tmp_path / "outputs").exists()


# ------------------------------------------------------------------------------------------------ errors


@pytest.mark.skipif(torch.cuda.is_available(), reason="this machine has a GPU")
def test_a_gpu_experiment_without_a_gpu_says_how_to_run_it_on_the_cpu(tmp_path):
    r = cli("lc_active.train", "+experiment=vkitti_3curtains", cwd=tmp_path)
    assert r.returncode == 2
    assert r.stderr.strip() == (
        f"error: this run asks for a GPU (trainer.accelerator=gpu) but torch {torch.__version__} is a CPU-only build. "
        "To run it on the CPU, add trainer=cpu to the command (trainer=ddp_cpu for two CPU processes); the "
        "paper-scale experiments are slow there (~2.4 s per sample), so also consider a shorter trainer.max_steps. "
        'For a GPU, install the CUDA builds of torch and spconv (docs/INSTALL.md).'
    ) if torch.version.cuda is None else "trainer=cpu" in r.stderr
    assert not (tmp_path / "outputs").exists()  # Hydra's run folder was removed again


def test_a_missing_dataset_is_one_line_and_leaves_no_run_folder(tmp_path):
    r = cli("lc_active.train", "+experiment=vkitti_3curtains", "trainer=cpu", cwd=tmp_path, env={"DATADIR": str(tmp_path / "datasets")})
    assert r.returncode == 2
    assert "Traceback" not in r.stderr and "Traceback" not in r.stdout
    line = last_line(r.stderr)
    assert line.startswith(f"error: Virtual KITTI root {tmp_path / 'datasets' / 'vkitti'} does not exist: download Virtual KITTI 1.3.1")
    assert line.endswith("or point DATADIR (or paths.data_dir=DIR) at the folder that holds vkitti/, or use the built-in "
                         "synthetic data instead (+experiment=synthetic_3curtains, generated on first use; or "
                         "`python -m lc_active.data.synthetic --out DIR --frames N --seed S`)")  # fmt: skip
    assert not (tmp_path / "outputs").exists()


def test_a_truncated_depth_png_stops_the_run_before_training_naming_the_file_and_the_fix(tmp_path, smoke_data):
    data = tmp_path / "data"
    shutil.copytree(smoke_data, data)
    png = data / "vkitti_1.3.1_depthgt/train/clone/00001.png"
    png.write_bytes(png.read_bytes()[:200])
    r = cli("lc_active.train", "+experiment=smoke", f"data.train_dataset.root={data}", "threads=1", cwd=tmp_path)
    assert r.returncode == 2
    assert last_line(r.stderr) == (
        f"error: Virtual KITTI data at {data}: 1 of 6 files are missing, corrupt or changed: "
        "vkitti_1.3.1_depthgt/train/clone/00001.png (checksum differs from the manifest). "
        f"Regenerate them with `python -m lc_active.data.synthetic --from-manifest {data / 'manifest_train.json'}`"
    )
    assert "Traceback" not in r.stderr and "Epoch 0" not in r.stdout + r.stderr  # stopped before training
    assert not (tmp_path / "outputs").exists()


def test_evaluate_without_a_checkpoint_is_one_line(tmp_path):
    r = cli("lc_active.evaluate", "+experiment=smoke", "ckpt_path=runs/missing.ckpt", cwd=tmp_path)
    assert r.returncode == 2
    assert r.stderr.strip() == (f"error: checkpoint {tmp_path / 'runs/missing.ckpt'} does not exist; pass "
                                "ckpt_path=<run dir>/checkpoints/last.ckpt of a training run")  # fmt: skip
    assert not (tmp_path / "outputs").exists()


# ------------------------------------------------------------------------------------------------ names


def test_run_and_evaluation_names(tmp_path):
    assert run_name(tmp_path / "outputs/synthetic_3curtains/2026-12-15_08-44-15") == "synthetic_3curtains_2026-12-15_08-44-15"
    assert run_name(tmp_path / "multirun/smoke/2026-12-15_08-44-15/3") == "smoke_2026-12-15_08-44-15_3"
    assert checkpoint_run("results/runs/dp3_s0/checkpoints/last.ckpt") == "dp3_s0"
    assert checkpoint_run("results/runs/dp3_s0/checkpoints/epoch=0-step=250.ckpt") == "dp3_s0-epoch-0-step-250"
    assert evaluation_name("results/runs/dp3_s0/checkpoints/last.ckpt", "greedy_minvel", None, 10) == "dp3_s0_greedy_minvel_none_k10"
    assert noise_label(CurtainNoise.preset("paper10")) == "paper10" and noise_label(None) == "none"
    assert noise_label(CurtainNoise(0.2, 0.0, 0.1)) == "dropout 0.2, spurious 0, jitter 0.1"


# ------------------------------------------------------------------------------------------------ signals


def test_sigterm_during_evaluate_exits_143_after_writing_what_was_finished(tmp_path, smoke_data, smoke_ckpt):
    """The real command in a subprocess, SIGTERM once the test sweep has been written (the noise sweep, the
    figures and a long timing study are still to come)."""
    args = [sys.executable, "-m", "lc_active.evaluate", "+experiment=smoke", f"ckpt_path={smoke_ckpt}",
            f"data.train_dataset.root={smoke_data}", "threads=1", "callbacks.timing.num_frames=2",
            "+callbacks.timing.warmup=500", "trainer.enable_progress_bar=false"]  # fmt: skip
    env = {**os.environ, "OMP_NUM_THREADS": "1", "WANDB_MODE": "disabled", "PYTHONUNBUFFERED": "1"}
    proc = subprocess.Popen(args, cwd=tmp_path, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        for line in proc.stdout:
            if line.startswith("**sweep (test"):
                proc.send_signal(signal.SIGTERM)
                break
        rest, err = proc.communicate(timeout=120)
    finally:
        proc.kill()
    assert proc.returncode == 143
    folder = tmp_path / "outputs" / "evaluate" / "smoke_run_dp_none_k2"
    (run,) = folder.iterdir()  # outputs/evaluate/<checkpoint run>_<planner>_<noise>_k<K>/<date>/
    assert last_line(err).startswith(f"lc_active.evaluate: stopped by SIGTERM while testing; wrote in {run}: ")
    assert (run / "config.yaml").is_file() and (run / "sweep_test.md").is_file() and not (run / "timing.md").exists()
    assert (run / "sweep_test.md").read_text().startswith(
        "**sweep (test, 3 frames): checkpoint smoke_run step 4, planner dp, noise none**")


class SelfSignal(L.Callback):
    """Sends this process a real signal at a given point of a real run."""

    def __init__(self, signum: int, hook: str, at: int = 0):
        self.signum, self.hook, self.at, self.count = signum, hook, at, 0
        setattr(self, hook, self._maybe)

    def _maybe(self, trainer, *args, **kwargs):
        if self.count == self.at:
            os.kill(os.getpid(), self.signum)
        self.count += 1


def killer(signum, hook, at=0):
    return [f"+callbacks.kill._target_={__name__}.SelfSignal", f"+callbacks.kill.signum={int(signum)}",
            f"+callbacks.kill.hook={hook}", f"+callbacks.kill.at={at}"]  # fmt: skip


def smoke(compose, smoke_data, out, *overrides, config_name="train"):
    return compose(["+experiment=smoke", f"data.train_dataset.root={smoke_data}", "threads=1",
                    "trainer.enable_progress_bar=false", *overrides], out, config_name=config_name)  # fmt: skip


def test_sigterm_during_the_test_batches_writes_the_partial_sweep(compose, smoke_data, smoke_ckpt, tmp_path, capsys):
    cfg = smoke(compose, smoke_data, tmp_path, f"ckpt_path={smoke_ckpt}", "callbacks=default",
                *killer(signal.SIGTERM, "on_test_batch_end"), config_name="evaluate")  # fmt: skip
    with pytest.raises(SystemExit) as e:
        run_entry_point("lc_active.evaluate", tmp_path, lambda guard: evaluate(cfg, guard))
    assert e.value.code == 143
    table = (tmp_path / "sweep_test_partial.md").read_text()
    assert table.startswith("**sweep (test, 2 frames, INTERRUPTED: only the frames finished): checkpoint smoke_run step 4, "
                            "planner dp, noise none**")  # fmt: skip
    assert "| 2 |" in table and not (tmp_path / "sweep_test.md").exists()
    assert "lc_active.evaluate: stopped by SIGTERM while testing" in capsys.readouterr().err


@pytest.mark.parametrize("signum,code", [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_a_signal_during_a_training_step_finishes_the_step_and_saves_a_checkpoint(signum, code, compose, smoke_data, tmp_path, capsys):
    cfg = smoke(compose, smoke_data, tmp_path, *killer(signum, "on_before_optimizer_step", at=1), "trainer.max_steps=8")
    with pytest.raises(SystemExit) as e:
        run_entry_point("lc_active.train", tmp_path, lambda guard: train(cfg, guard))
    assert e.value.code == code
    ckpt = tmp_path / "checkpoints" / "last.ckpt"
    assert checkpoint_step(ckpt) == 2  # the step that was running when the signal came was finished first
    err = capsys.readouterr().err
    assert f"lc_active.train: stopped by {signal.Signals(signum).name} while training at step 2" in err
    assert err.rstrip().endswith(f"resume with ckpt_path={ckpt}")
    assert not isinstance(getattr(signal.getsignal(signal.SIGTERM), "__self__", None), RunGuard)  # handlers restored


def test_a_signal_before_the_run_started_removes_the_run_folder(compose, smoke_data, tmp_path, capsys):
    run = tmp_path / "outputs" / "smoke" / "2026-01-01_00-00-00"
    run.mkdir(parents=True)
    (run / "train.log").write_text("")  # as Hydra leaves it
    cfg = smoke(compose, smoke_data, run, *killer(signal.SIGTERM, "setup"))
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        with pytest.raises(SystemExit) as e:
            run_entry_point("lc_active.train", run, lambda guard: train(cfg, guard))
    finally:
        os.chdir(cwd)
    assert e.value.code == 143
    assert not (tmp_path / "outputs").exists()
    assert capsys.readouterr().err.strip() == f"lc_active.train: stopped by SIGTERM before the run started; removed {run}"
