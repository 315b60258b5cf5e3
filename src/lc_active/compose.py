"""The configuration an entry point would run with, composed in-process (for tests, benchmarks and notebooks)."""

from __future__ import annotations

from pathlib import Path


def compose_config(overrides: list[str], output_dir: Path, config_name: str = "train"):
    """Compose the real ``conf/{config_name}.yaml`` with Hydra ``overrides`` as ``python -m lc_active.train``
    would, with Hydra's run dir (``${hydra:runtime.output_dir}``) set to ``output_dir``; the ``hydra`` node itself is
    removed from the returned ``DictConfig``."""
    from hydra import compose, initialize_config_dir
    from hydra.core.hydra_config import HydraConfig
    from omegaconf import open_dict

    from lc_active.train import CONFIG_DIR

    with initialize_config_dir(config_dir=CONFIG_DIR, version_base="1.3"):
        cfg = compose(config_name=config_name, overrides=overrides, return_hydra_config=True)
        cfg.hydra.runtime.output_dir = str(output_dir)
        HydraConfig.instance().set_config(cfg)
        with open_dict(cfg):
            del cfg["hydra"]
    return cfg
