"""spconv on CPU: the backward shim is needed and sufficient; gradients flow through the sparse encoder."""

import pytest
import torch

from lc_active.models.second import SECOND, spconv_compat
from lc_active.models.second.spconv_compat import spconv


def _tiny_sparse_net(dtype=torch.float32):
    torch.manual_seed(0)
    net = spconv.SparseSequential(
        spconv.SubMConv3d(2, 3, 3, padding=1, bias=False, indice_key="s0"),
        spconv.SparseConv3d(3, 2, 3, stride=2, padding=1, bias=False),
    ).to(dtype)
    coords = torch.tensor([[0, 1, 1, 1], [0, 1, 2, 1], [0, 2, 2, 2], [1, 0, 0, 0], [1, 3, 3, 3]], dtype=torch.int32)
    feats = torch.randn(coords.shape[0], 2, dtype=dtype, requires_grad=True)
    return net, coords, feats


def _run(net, coords, feats):
    return net(spconv.SparseConvTensor(feats, coords, [4, 4, 4], 2)).dense()


def test_shim_is_installed_on_import():
    assert spconv_compat.is_installed()


def test_cpu_backward_works_with_shim():
    net, coords, feats = _tiny_sparse_net()
    (_run(net, coords, feats) ** 2).sum().backward()
    assert feats.grad is not None and torch.isfinite(feats.grad).all() and feats.grad.abs().sum() > 0
    assert all(p.grad is not None and p.grad.abs().sum() > 0 for p in net.parameters())


@pytest.mark.skipif(torch.cuda.is_available(), reason="the original spconv backward only fails without CUDA")
def test_cpu_backward_fails_without_shim():
    net, coords, feats = _tiny_sparse_net()
    spconv_compat.uninstall()
    try:
        with pytest.raises(AssertionError, match="CUDA"):
            (_run(net, coords, feats) ** 2).sum().backward()
    finally:
        spconv_compat.install()
    assert spconv_compat.is_installed()


def test_sparse_gradients_match_finite_differences():
    net, coords, feats = _tiny_sparse_net()
    w = torch.randn_like(_run(net, coords, feats))
    f = lambda x: (_run(net, coords, x) * w).sum()  # noqa: E731
    f(feats).backward()
    eps = 1e-2
    for i, j in [(0, 0), (2, 1), (4, 0)]:
        e = torch.zeros_like(feats)
        e[i, j] = eps
        with torch.no_grad():
            fd = (f(feats + e) - f(feats - e)) / (2 * eps)  # f is linear in feats: exact up to rounding
        assert abs(float(fd) - float(feats.grad[i, j])) < 1e-3 * max(1.0, abs(float(fd)))


def test_gradients_flow_through_all_sparse_layers_of_the_model():
    m = SECOND(point_cloud_range=[0, -6.4, -3, 12.8, 6.4, 1], middle_channels=[4, 8, 8, 8], rpn_filters=8, rpn_layers=1,
               rpn_upsample_filters=8, post_center_range=None)
    m.train()
    g = torch.Generator().manual_seed(0)
    n = 1500
    pts = torch.stack([torch.randint(0, 2, (n,), generator=g).float(), torch.rand(n, generator=g) * 12.8,
                       (torch.rand(n, generator=g) - 0.5) * 12.8, torch.rand(n, generator=g) * 3 - 2.5, torch.ones(n)], 1)
    out = m(pts, 2)
    loss = m.loss(out, [torch.tensor([[6.0, 0.0, -1.0, 3.9, 1.6, 1.56, 0.3]]), torch.zeros(0, 7)])["loss"]
    loss.backward()
    sparse_convs = [mod for mod in m.middle.modules() if isinstance(mod, (spconv.SubMConv3d, spconv.SparseConv3d))]
    assert len(sparse_convs) == 14  # 2 + (1 + 2) + (1 + 3) + (1 + 3) + 1 as in SpMiddleFHD
    for conv in sparse_convs:
        assert conv.weight.grad is not None and torch.isfinite(conv.weight.grad).all() and conv.weight.grad.abs().sum() > 0
