import os

import pytest
import torch

from lc_active.compose import compose_config

os.environ.setdefault("WANDB_MODE", "disabled")


@pytest.fixture(autouse=True)
def _one_torch_thread():
    """Tests use small tensors: extra intra-op threads only contend for the cores (and thrash when the
    machine is shared), so every test runs with one torch thread."""
    before = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(before)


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
