"""Trained models shipped inside the package (``lc_active/pretrained/<name>.ckpt``), usable by name.

    python -m lc_active.evaluate ckpt_path=synthetic_3curtains +experiment=synthetic_3curtains
    python -m lc_active.pretrained                      # list the shipped models and how they were made
    python -m lc_active.pretrained export RUN_DIR NAME  # ship a training run's last checkpoint (maintainers)

A shipped checkpoint is a Lightning checkpoint reduced to what evaluation needs (the weights, no optimiser
state; ~1 MB) plus a ``lc_active`` record: the run's resolved configuration groups that define the model and
its inputs (``model``, ``sensor``, ``lidar``, ``curtain``, data generator), the command and commit that
produced it, and its test AP. :func:`check_compatible` compares that record with the configuration it is
used with, and :func:`load_detector` builds the detector from the record and loads the weights strictly, so a
checkpoint that no longer matches the code or the configuration fails with a message saying what differs.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path
from typing import Any

import torch
from omegaconf import OmegaConf

__all__ = ["PRETRAINED_DIR", "available", "resolve_checkpoint", "read_record", "check_compatible", "load_detector",
           "few_frame_records", "few_frame_ap", "CROSS_MACHINE_ABS_TOL", "export"]

PRETRAINED_DIR = Path(__file__).resolve().parent / "pretrained"
RECORDED_GROUPS = ("model", "sensor", "lidar", "curtain")  # what a checkpoint's weights and inputs depend on
GENERATOR_KEY = "data.prepare.generator"
RUN_KEYS = ("sensor", "lidar", "curtain", "planner", "noise", "uncertainty_reduce", "utility", "prior_occupancy",
            "return_feature", "calibration")
FEW_FRAMES, FEW_CURTAINS = 8, 1  # the quick check: AP on the first test frames after 0 and 1 curtains
CROSS_MACHINE_ABS_TOL = 1e-3
"""AP points by which a value recomputed on another machine may differ from the one recorded at export. Measured
(``benchmarks/cross_cpu_tolerance.py``, the shipped model's few-frame check): on an AMD EPYC with AVX-512, 12 of
the 72 recorded values (all AOS) differ by up to 5.6e-8 points and no 3D / BEV / 2D value differs; float32-rounding
noise of up to 64 ulps on every detection moves AOS by at most 1e-5 points; dropping one detection changes some
value by at least 0.079 points, 79x this tolerance."""


def available() -> list[str]:
    """Names of the shipped models."""
    return sorted(p.stem for p in PRETRAINED_DIR.glob("*.ckpt"))


def resolve_checkpoint(ckpt_path: str | Path) -> Path:
    """A checkpoint path, or the name of a shipped model -> the checkpoint file (raises if neither exists)."""
    path = Path(str(ckpt_path))
    if path.is_file():
        return path
    shipped = PRETRAINED_DIR / f"{ckpt_path}.ckpt"
    if shipped.is_file():
        return shipped
    names = ", ".join(available()) or "none"
    raise FileNotFoundError(
        f"checkpoint {ckpt_path} does not exist and is not a shipped model (shipped: {names}); pass "
        "ckpt_path=<run dir>/checkpoints/last.ckpt of a training run or the name of a shipped model"
    )


def read_record(path: str | Path) -> dict[str, Any] | None:
    """The ``lc_active`` record of a checkpoint (None for plain training checkpoints)."""
    return torch.load(resolve_checkpoint(path), map_location="cpu", weights_only=False).get("lc_active")


ADDED_SETTINGS = {"model.matching": "nearest_bev", "model.regress_min_points": 0, "model.error_head": False,
                  "model.class_head": "anchors"}
"""Settings added after models were recorded, with the value every earlier model was trained with: a record that
lacks one of them is read as having that value."""


def _differences(recorded: Any, current: Any, prefix: str) -> list[str]:
    if isinstance(recorded, dict) and isinstance(current, dict):
        out = []
        for key in sorted(set(recorded) | set(current)):
            name = f"{prefix}.{key}"
            out += _differences(recorded.get(key, ADDED_SETTINGS.get(name, "<missing>")), current.get(key, "<missing>"), name)
        return out
    return [] if recorded == current else [f"{prefix}: checkpoint {recorded!r}, config {current!r}"]


def _generator(cfg) -> dict | None:
    """The synthetic generator of a run's data: ``data.prepare.generator`` with the relief preset's fields
    (``data.prepare.relief``, ``conf/relief/``) over it; None for real datasets."""
    gen = OmegaConf.to_container(OmegaConf.select(cfg, GENERATOR_KEY), resolve=True)
    relief = OmegaConf.select(cfg, "data.prepare.relief")
    return {**gen, **OmegaConf.to_container(relief, resolve=True)} if gen is not None and relief is not None else gen


def check_compatible(record: dict[str, Any], cfg) -> None:
    """Raise ``ValueError`` naming every recorded setting (model, sensor, LiDAR, curtain, data generator)
    that differs in ``cfg`` (a resolved or resolvable run configuration)."""
    current = {g: OmegaConf.to_container(cfg[g], resolve=True) for g in RECORDED_GROUPS}
    current[GENERATOR_KEY] = _generator(cfg)
    diffs = []
    for key, value in record["config"].items():
        if key == "model":  # the optimiser's settings only matter for training
            value, now = ({k: v for k, v in d.items() if k != "optim"} for d in (value, current["model"]))
            diffs += _differences(value, now, key)
            continue
        diffs += _differences(value, current.get(key, "<missing>"), key)
    if diffs:
        raise ValueError(
            f"the checkpoint was trained with other settings than this run uses ({len(diffs)} differ):\n  "
            + "\n  ".join(diffs[:12])
            + f"\nit was produced by: {record['command']}; compose the same experiment (e.g. +experiment="
            f"{record.get('experiment', '...')}) or retrain"
        )


def load_detector(name_or_path: str | Path, map_location: str | torch.device = "cpu") -> tuple[torch.nn.Module, dict[str, Any]]:
    """Build a shipped model's detector from its record and load its weights (strictly).

    Returns ``(detector in eval mode, record)``. Raises ``ValueError`` when the weights do not fit the
    detector the current code builds from the recorded configuration (the code changed: retrain and export).
    """
    from hydra.utils import instantiate

    ckpt = torch.load(resolve_checkpoint(name_or_path), map_location=map_location, weights_only=False)
    record = ckpt.get("lc_active")
    if record is None:
        raise ValueError(f"{name_or_path} has no lc_active record; load training checkpoints with lc_active.evaluate")
    detector = instantiate(OmegaConf.create(record["config"]["model"]))
    state = {k.removeprefix("detector."): v for k, v in ckpt["state_dict"].items()}
    try:
        detector.load_state_dict(state, strict=True)
    except RuntimeError as err:
        raise ValueError(
            f"the weights of {name_or_path} do not fit the detector this code builds from its recorded config "
            f"(the model code changed since {record['commit']}): retrain with `{record['command']}` and export it "
            f"again (python -m lc_active.pretrained export RUN_DIR NAME)\n{err}"
        ) from None
    return detector.eval(), record


def few_frame_records(name_or_path: str | Path, frames: int = FEW_FRAMES,
                      curtains: int = FEW_CURTAINS) -> list[tuple[str, tuple[dict, list[dict]]]]:
    """The KITTI records (:func:`lc_active.evaluation.kitti.kitti_records`: frame id, GT, detections after
    0..``curtains`` curtains) of the shipped model on the first ``frames`` frames of the synthetic test split it
    was evaluated on (the held-out world), regenerated from its recorded generator, test-world overrides and seed."""
    import tempfile

    from lc_active.active import build_loop
    from lc_active.data.scene import collate_scenes
    from lc_active.data.synthetic import GeneratorConfig, generate_dataset
    from lc_active.data.vkitti import VKittiDataset
    from lc_active.evaluation.kitti import kitti_records

    detector, record = load_detector(name_or_path)
    cfg = OmegaConf.create(record["run"])
    gen = record["config"][GENERATOR_KEY]
    loop = build_loop(cfg)
    test_world = {**gen, **record.get("test_generator", {})}  # the held-out world's own street statistics
    with tempfile.TemporaryDirectory() as tmp:
        generate_dataset(tmp, frames, record["test_seed"], GeneratorConfig(**test_world), world="test", progress=False)
        dataset = VKittiDataset(tmp, worlds=["test"], variations=["clone"], scale=gen["scale"])
        scenes = collate_scenes([dataset[i] for i in range(len(dataset))])
    steps = loop.run(detector, scenes.depth, scenes.camera, curtains, generator=torch.Generator().manual_seed(0), scenes=scenes)
    return kitti_records(scenes, steps)


def few_frame_ap(name_or_path: str | Path, frames: int = FEW_FRAMES, curtains: int = FEW_CURTAINS) -> list[dict[str, float]]:
    """AP (the sweep's keys) after 0..``curtains`` curtains on the first ``frames`` frames of the synthetic
    test split the shipped model was evaluated on (:func:`few_frame_records`).

    The detector is deterministic at any thread count, so on the machine type that exported the model this
    reproduces ``record["few_frame_ap"]`` exactly. On another CPU the detector's floats differ in the last bits,
    and so can AOS values: compare across machines with :data:`CROSS_MACHINE_ABS_TOL`.
    """
    from lc_active.evaluation.kitti import evaluate

    records = few_frame_records(name_or_path, frames, curtains)
    gts = [gt for _, (gt, _) in records]
    return [evaluate(gts, [dts[k] for _, (_, dts) in records]) for k in range(curtains + 1)]


def export(run_dir: Path, name: str, test_ap: dict[str, float] | None = None, commit: str | None = None) -> Path:
    """Reduce ``run_dir/checkpoints/last.ckpt`` to a shipped checkpoint ``PRETRAINED_DIR/<name>.ckpt``,
    recording the run's configuration, command, commit, test AP and its :func:`few_frame_ap`."""
    run_dir = Path(run_dir)
    ckpt = torch.load(run_dir / "checkpoints" / "last.ckpt", map_location="cpu", weights_only=False)
    cfg = OmegaConf.load(run_dir / "config.yaml")
    log = run_dir.with_suffix(".log")
    repo = PRETRAINED_DIR.parents[2]
    command = log.read_text().splitlines()[0] if log.exists() else f"(see {run_dir / 'config.yaml'})"
    command = command.replace(sys.executable, "python").replace(f"{repo}/", "")  # as a user types it, from the repo root
    if commit is None:  # the code that trained it; default: the checkout's HEAD
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, cwd=repo).stdout.strip()
    config = {g: OmegaConf.to_container(cfg[g], resolve=True) for g in RECORDED_GROUPS}
    config[GENERATOR_KEY] = _generator(cfg)  # with the relief preset's fields
    resolved = OmegaConf.to_container(cfg, resolve=True)
    record = dict(config=config, run={k: resolved[k] for k in RUN_KEYS if k in resolved},
                  test_seed=int(cfg.data.prepare.splits.test.seed),
                  test_generator=OmegaConf.to_container(cfg.data.prepare.splits.test.get("generator") or {}, resolve=True),
                  command=command, commit=commit or "unknown",
                  experiment=cfg.get("task_name"), global_step=int(ckpt["global_step"]), test_ap=dict(test_ap or {}),
                  seed=int(cfg.seed), torch=str(torch.__version__),  # a str: Lightning loads weights_only
                  bn_statistics=str(cfg.get("bn_statistics") or "running"))  # a run from before the setting: running
    small = {k: ckpt[k] for k in ("epoch", "global_step", "pytorch-lightning_version", "state_dict", "hparams_name", "hyper_parameters") if k in ckpt}
    small["lc_active"] = record
    PRETRAINED_DIR.mkdir(parents=True, exist_ok=True)
    out = PRETRAINED_DIR / f"{name}.ckpt"
    torch.save(small, out)
    record["few_frame_ap"] = few_frame_ap(out)  # evaluates the file as a user loads it, then the record keeps the result
    torch.save(small, out)
    return out


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="cmd")
    exp = sub.add_parser("export", help="ship RUN_DIR/checkpoints/last.ckpt as NAME")
    exp.add_argument("run_dir", type=Path)
    exp.add_argument("name")
    exp.add_argument("--ap", nargs=2, action="append", metavar=("KEY", "VALUE"), default=[], help="test AP to record")
    exp.add_argument("--commit", help="the commit whose code trained the run (default: HEAD)")
    args = parser.parse_args(argv)
    if args.cmd == "export":
        print(export(args.run_dir, args.name, {k: float(v) for k, v in args.ap}, args.commit))
        return
    for name in available():
        rec = read_record(name)
        aps = ", ".join(f"{k} {v:.1f}" for k, v in rec["test_ap"].items())
        print(f"{name}: step {rec['global_step']}, commit {rec['commit']}, BatchNorm statistics "
              f"{rec.get('bn_statistics', 'running')}, test AP: {aps or 'not recorded'}\n  made by: {rec['command']}")
    if not available():
        print("no shipped models", file=sys.stderr)


if __name__ == "__main__":
    main()
