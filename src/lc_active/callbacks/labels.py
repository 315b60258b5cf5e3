"""Names that tell a reader which weights, planner and noise a table, plot or output folder shows."""

from __future__ import annotations

import re
from functools import lru_cache
from pathlib import Path

import torch
from lightning.pytorch.trainer.states import TrainerFn

from lc_active import pretrained
from lc_active.sensors.noise import CurtainNoise

__all__ = ["run_name", "checkpoint_run", "checkpoint_step", "evaluation_name", "noise_label", "weights_label", "run_title"]

_DATE = re.compile(r"^\d{4}-\d{2}-\d{2}([_T]\d{2}[-:]\d{2}[-:]\d{2})?$")


def _safe(text: str) -> str:
    """``text`` with every run of characters other than letters, digits, ``.``, ``_`` and ``-`` replaced by ``-``."""
    return re.sub(r"[^A-Za-z0-9._-]+", "-", text).strip("-")


def run_name(run_dir: str | Path) -> str:
    """A short name of a run folder: its name, prefixed by its parents' while it is a date or a number.

    ``outputs/synthetic_3curtains/2026-12-15_08-44-15`` -> ``synthetic_3curtains_2026-12-15_08-44-15``,
    ``results/runs/dp3_s0`` -> ``dp3_s0``, ``multirun/smoke/2026-12-15_08-44-15/3`` -> ``smoke_2026-12-15_08-44-15_3``.
    """
    parts: list[str] = []
    for part in reversed(Path(run_dir).absolute().parts):
        parts.insert(0, part)
        if not (_DATE.match(part) or part.isdigit()):
            break
    return _safe("_".join(parts))


def checkpoint_run(ckpt_path: str | Path) -> str:
    """The run a checkpoint belongs to (``<run>/checkpoints/<file>.ckpt`` -> :func:`run_name` of ``<run>``),
    with the file's stem appended unless it is ``last`` (``dp3_s0``, ``dp3_s0-epoch-0-step-250``); a shipped
    model (:mod:`lc_active.pretrained`), by name or by its file, is its name (``synthetic_3curtains``)."""
    try:
        ckpt = pretrained.resolve_checkpoint(ckpt_path)
    except FileNotFoundError:  # named in a folder name before the entry point reports it missing
        ckpt = Path(ckpt_path)
    if ckpt.resolve().parent == pretrained.PRETRAINED_DIR.resolve():
        return _safe(ckpt.stem)
    run = ckpt.parent.parent if ckpt.parent.name == "checkpoints" else ckpt.parent
    name = run_name(run)
    return name if ckpt.stem == "last" else f"{name}-{_safe(ckpt.stem)}"


@lru_cache(maxsize=8)
def _step_of(path: str, mtime_ns: int) -> int | None:
    try:  # memory-mapped: the tensors are not read
        ckpt = torch.load(path, map_location="cpu", mmap=True, weights_only=True)
    except Exception:  # noqa: BLE001 - a checkpoint with other objects in it
        ckpt = torch.load(path, map_location="cpu", mmap=True, weights_only=False)
    step = ckpt.get("global_step") if isinstance(ckpt, dict) else None
    return int(step) if step is not None else None


def checkpoint_step(ckpt_path: str | Path) -> int | None:
    """The optimiser step a Lightning checkpoint was saved at (its ``global_step``), or None."""
    path = Path(ckpt_path)
    return _step_of(str(path.absolute()), path.stat().st_mtime_ns)


def noise_label(noise) -> str:
    """``"none"``, a preset name (``"paper10"``), or the three levels of a custom :class:`CurtainNoise`."""
    if noise is None or isinstance(noise, str):
        return noise or "none"
    for name in ("none", "paper10"):
        if noise == CurtainNoise.preset(name):
            return name
    return f"dropout {noise.dropout:g}, spurious {noise.spurious_fraction:g}, jitter {noise.jitter_fraction:g}"


def evaluation_name(ckpt_path: str | Path, planner: str, noise, curtains: int) -> str:
    """Folder name of an evaluation: ``<checkpoint run>_<planner>_<noise>_k<curtains>`` (e.g. ``dp3_s0_dp_none_k10``)."""
    return _safe(f"{checkpoint_run(ckpt_path)}_{planner}_{noise_label(noise)}_k{curtains}")


def weights_label(trainer) -> str:
    """``checkpoint <run> step <N>`` of the weights ``trainer`` runs: the checkpoint a test or validate call
    loaded, else (training, or a test with the weights in memory) this run's own, at the current step."""
    ckpt = trainer.ckpt_path if trainer.state.fn in (TrainerFn.TESTING, TrainerFn.VALIDATING) else None
    if ckpt:  # a test does not restore the step counter: read it from the file
        step = checkpoint_step(ckpt)
        return f"checkpoint {checkpoint_run(ckpt)} step {'?' if step is None else step}"
    return f"checkpoint {run_name(trainer.default_root_dir)} step {trainer.global_step}"


def planner_label(name: str, planner) -> str:
    """``name`` (the planner's config name), and for a ground-truth planner that mixes (``oracle_fraction < 1``, e.g.
    at the end of a schedule) its share and what places the other curtains, e.g. ``oracle (ground-truth share 0.00,
    the rest by RandomFrontoparallelPlanner)`` or ``(..., the rest by FixedDepthPlanner at 30 m)``."""
    share = getattr(planner, "oracle_fraction", None)
    if share is None or share >= 1.0:
        return name
    fallback = getattr(planner, "fallback", None)
    rest = "the DP on the map" if fallback is None else str(fallback)
    return f"{name} (ground-truth share {share:.2f}, the rest by {rest})"


def run_title(trainer, planner: str | None = None, noise=None) -> str:
    """One line for a title: weights (run and step), planner and noise, e.g.
    ``checkpoint dp3_s0 step 1500, planner dp, noise none``."""
    parts = [weights_label(trainer)]
    if planner:
        parts.append(f"planner {planner}")
    parts.append(f"noise {noise_label(noise)}")
    return ", ".join(parts)
