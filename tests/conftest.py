import os
from pathlib import Path

import pytest
import torch

os.environ.setdefault("WANDB_MODE", "disabled")


@pytest.fixture(autouse=True)
def _one_torch_thread():
    """Tests use small tensors: extra intra-op threads only contend for the cores (and thrash when the
    machine is shared), so every test runs with one torch thread."""
    before = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(before)


def compose_config(overrides: list[str], output_dir: Path, config_name: str = "train"):
    """Compose the real ``conf/{config_name}.yaml`` (as the entry points do), Hydra's run dir = ``output_dir``."""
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


@pytest.fixture
def compose():
    return compose_config


@pytest.fixture(scope="session")
def smoke_data(tmp_path_factory):
    """A tiny synthetic dataset (4 train / 2 val / 3 test frames at quarter resolution), generated once."""
    from hydra.utils import instantiate

    root = tmp_path_factory.mktemp("smoke_data")
    cfg = compose_config(["+experiment=smoke", f"data.train_dataset.root={root}"], tmp_path_factory.mktemp("out"))
    instantiate(cfg.data.prepare)()
    return root
