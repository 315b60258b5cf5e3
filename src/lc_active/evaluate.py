"""Evaluate a checkpoint: ``python -m lc_active.evaluate ckpt_path=PATH [+experiment=NAME] [planner=...]``.

Any planner, number of curtains (``eval_curtains``), noise preset (``noise``) and dataset (``data``) can be
combined with any checkpoint whose detector preset (``model``) matches.
"""

from __future__ import annotations

import os
from pathlib import Path

import hydra
from omegaconf import DictConfig

from lc_active.train import CONFIG_DIR, build

__all__ = ["evaluate", "main"]


def evaluate(cfg: DictConfig) -> dict[str, float]:
    """Run the test stage (sweeps, timing, figures) with the checkpoint's weights."""
    ckpt = Path(cfg.ckpt_path)
    if not ckpt.is_file():
        raise FileNotFoundError(
            f"checkpoint {ckpt} does not exist; pass ckpt_path=<run dir>/checkpoints/last.ckpt of a training run"
        )
    datamodule, module, trainer = build(cfg)
    trainer.test(module, datamodule=datamodule, ckpt_path=str(ckpt))
    return {k: float(v) for k, v in trainer.callback_metrics.items()}


@hydra.main(version_base="1.3", config_path=CONFIG_DIR, config_name="evaluate")
def main(cfg: DictConfig) -> None:
    os.environ.setdefault("WANDB_MODE", "offline")
    evaluate(cfg)


if __name__ == "__main__":
    main()
