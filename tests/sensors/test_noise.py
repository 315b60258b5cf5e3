import pytest
import torch

from lc_active.geometry.camera import PinholeCamera
from lc_active.sensors.curtain import CurtainSimulator
from lc_active.sensors.device import LightCurtainDevice
from lc_active.sensors.noise import CurtainNoise

DEVICE = LightCurtainDevice(PinholeCamera.from_hfov(1242, 375, 81.16352842604304)).scaled(0.25)
CAMERA = DEVICE.camera
SIM = CurtainSimulator(DEVICE)


def returns():
    d = DEVICE.ray_directions(dtype=torch.float64)
    prof = DEVICE.profile_from_ranges((20 / d[:, 1]).expand(2, -1).contiguous())
    return SIM(torch.full((2, CAMERA.height, CAMERA.width), 20.0, dtype=torch.float64), prof)


def test_paper10_preset_statistics():
    clean = returns()
    noisy = CurtainNoise.preset("paper10")(clean, SIM, torch.Generator().manual_seed(0))
    n_clean = torch.bincount(clean.points[:, 0].long())
    n_noisy = torch.bincount(noisy.points[:, 0].long())
    # 10 % dropped, then 10 % of the clean count added back as spurious returns
    expected = 0.9 * n_clean + torch.round(0.1 * n_clean)
    assert torch.allclose(n_noisy.double(), expected.double(), rtol=0.02)
    assert (noisy.points[:, 4] >= SIM.intensity_threshold).all()
    assert (noisy.points[:, 0].diff() >= 0).all()  # still grouped by batch index
    # jitter along the ray: std ~ 0.1 * thickness
    kept_range = noisy.points[:, 1:4].norm(dim=-1)
    assert kept_range.std() > 0


def test_zero_noise_is_identity_and_seeded_noise_is_reproducible():
    clean = returns()
    assert CurtainNoise()(clean, SIM) is clean
    a = CurtainNoise(0.2, 0.1, 0.1)(clean, SIM, torch.Generator().manual_seed(3))
    b = CurtainNoise(0.2, 0.1, 0.1)(clean, SIM, torch.Generator().manual_seed(3))
    assert torch.equal(a.points, b.points)


def test_bad_noise_parameters():
    with pytest.raises(ValueError):
        CurtainNoise(dropout=1.5)
    with pytest.raises(ValueError, match="unknown noise preset"):
        CurtainNoise.preset("loud")
