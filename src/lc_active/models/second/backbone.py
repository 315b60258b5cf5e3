"""SECOND's RPNV2 with one block (the paper's BEV backbone) and the anchor head."""

from __future__ import annotations

import math

import torch
from torch import nn

__all__ = ["RPN", "AnchorHead", "ErrorHead"]


def _bn2d(c: int) -> nn.BatchNorm2d:
    return nn.BatchNorm2d(c, eps=1e-3, momentum=0.01)


class RPN(nn.Module):
    """One-block RPNV2: ZeroPad(1) + Conv3x3(stride 1) + BN + ReLU, ``num_layers`` x (Conv3x3 + BN + ReLU),
    then a 1x1 "deblock" ConvTranspose(k1, s1) + BN + ReLU. Spatial size is kept.

    Paper: in 128 -> 128 filters, 5 extra layers, 128 upsample filters.
    Shapes: (B, in_channels, H, W) -> (B, upsample_filters, H, W).
    """

    def __init__(self, in_channels: int, num_filters: int = 128, num_layers: int = 5, upsample_filters: int = 128) -> None:
        super().__init__()
        layers: list[nn.Module] = [
            nn.ZeroPad2d(1),
            nn.Conv2d(in_channels, num_filters, 3, stride=1, bias=False),
            _bn2d(num_filters),
            nn.ReLU(),
        ]
        for _ in range(num_layers):
            layers += [nn.Conv2d(num_filters, num_filters, 3, padding=1, bias=False), _bn2d(num_filters), nn.ReLU()]
        self.block = nn.Sequential(*layers)
        self.deblock = nn.Sequential(
            nn.ConvTranspose2d(num_filters, upsample_filters, 1, stride=1, bias=False), _bn2d(upsample_filters), nn.ReLU()
        )
        self.out_channels = upsample_filters

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.deblock(self.block(x))


class AnchorHead(nn.Module):
    """1x1 convolutions giving, per anchor (R rotations per BEV cell, one class):

    * ``cls_logits`` (B, R, H, W) -- sigmoid logits for "car";
    * ``box_preds``  (B, R, H, W, 7) -- box-coder residuals (see :mod:`.box_coder`);
    * ``dir_logits`` (B, R, H, W, 2) -- direction-bin logits.

    The classification bias starts at ``-log((1 - pi) / pi)`` with prior ``pi = 0.01`` (the usual focal-loss
    initialisation, as in OpenPCDet), so the first steps are not dominated by ~10^5 easy negatives.
    """

    def __init__(self, in_channels: int, num_anchors_per_loc: int = 2, box_code_size: int = 7, num_dir_bins: int = 2, prior: float = 0.01) -> None:
        super().__init__()
        self.r, self.code, self.nbins = num_anchors_per_loc, box_code_size, num_dir_bins
        self.conv_cls = nn.Conv2d(in_channels, self.r, 1)
        self.conv_box = nn.Conv2d(in_channels, self.r * box_code_size, 1)
        self.conv_dir = nn.Conv2d(in_channels, self.r * num_dir_bins, 1)
        nn.init.constant_(self.conv_cls.bias, -math.log((1 - prior) / prior))

    def forward(self, x: torch.Tensor) -> dict[str, torch.Tensor]:
        b, _, h, w = x.shape
        box = self.conv_box(x).view(b, self.r, self.code, h, w).permute(0, 1, 3, 4, 2).contiguous()
        dirs = self.conv_dir(x).view(b, self.r, self.nbins, h, w).permute(0, 1, 3, 4, 2).contiguous()
        return {"cls_logits": self.conv_cls(x), "box_preds": box, "dir_logits": dirs}


class ErrorHead(nn.Module):
    """Per-cell logit that the cell lies in the footprint of one of the detector's own errors (``lc_active.error_map``).

    Conv3x3 (``in_channels`` -> ``hidden``) + ReLU + Conv1x1 (-> 1), no BatchNorm (its statistics would depend on the
    batch's mix of curtain counts). It reads the RPN's features *detached*, so its loss leaves the detector's own
    weights as they would train without it. The bias starts at the prior ``pi = 0.01``, as the class head's.
    Shapes: (B, in_channels, H, W) -> (B, H, W).
    """

    def __init__(self, in_channels: int, hidden: int = 16, prior: float = 0.01) -> None:
        super().__init__()
        self.net = nn.Sequential(nn.Conv2d(in_channels, hidden, 3, padding=1), nn.ReLU(), nn.Conv2d(hidden, 1, 1))
        nn.init.constant_(self.net[-1].bias, -math.log((1 - prior) / prior))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.net(x.detach()).squeeze(1)
