"""SECOND's RPNV2 with one block (the paper's BEV backbone) and the anchor head."""

from __future__ import annotations

import math

import torch
from torch import nn

__all__ = ["RPN", "AnchorHead", "ErrorHead", "CLASS_HEADS", "heading_factored_logits"]

CLASS_HEADS = ("anchors", "heading")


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


def heading_factored_logits(objectness: torch.Tensor, heading: torch.Tensor) -> torch.Tensor:
    """Per-anchor car logits (B, R, H, W) of a class head that scores "a car here" apart from its heading.

    ``objectness`` (B, H, W) logits of a car centred in the cell, ``heading`` (B, R, H, W) logits of a softmax over its
    R anchor headings: the car probability of anchor r is ``p_r = sigmoid(o) * q_r / max_r' q_r'`` with ``q =
    softmax(heading)``, so the likeliest heading's anchor scores the objectness itself (its logit is ``o``) and the others
    less, in the ratio of their heading probabilities. Returned as ``log p - log(1 - p)``, stable for p near 0 and 1.
    """
    log_q = heading.log_softmax(dim=1)
    log_p = torch.nn.functional.logsigmoid(objectness).unsqueeze(1) + (log_q - log_q.max(dim=1, keepdim=True).values)
    log_p = log_p.clamp(max=-1e-30)  # p < 1: its logit stays finite
    return log_p - torch.log(-torch.expm1(log_p))


class AnchorHead(nn.Module):
    """1x1 convolutions giving, per anchor (R rotations per BEV cell, one class):

    * ``cls_logits`` (B, R, H, W) -- sigmoid logits for "car";
    * ``box_preds``  (B, R, H, W, 7) -- box-coder residuals (see :mod:`.box_coder`);
    * ``dir_logits`` (B, R, H, W, 2) -- direction-bin logits.

    ``class_head="anchors"`` (SECOND): one sigmoid per anchor. ``"heading"``: one objectness sigmoid per cell
    (``objectness_logits`` (B, H, W)) and a softmax over the R anchor headings (``heading_logits`` (B, R, H, W)), trained
    apart (:meth:`.SECOND.loss`); ``cls_logits`` is then their product (:func:`heading_factored_logits`), so decoding and
    every map read from it are unchanged. Why (``results/streets.md`` §24): SECOND's per-anchor sigmoid for a heading that
    holds few of the training positives learns a prior that no feature overcomes, where a linear reader of the same
    features tells the heading of half those cars.

    The classification (objectness) bias starts at ``-log((1 - pi) / pi)`` with prior ``pi = 0.01`` (the usual focal-loss
    initialisation, as in OpenPCDet), so the first steps are not dominated by ~10^5 easy negatives.
    """

    def __init__(self, in_channels: int, num_anchors_per_loc: int = 2, box_code_size: int = 7, num_dir_bins: int = 2,
                 prior: float = 0.01, class_head: str = "anchors") -> None:
        super().__init__()
        if class_head not in CLASS_HEADS:
            raise ValueError(f"unknown class_head {class_head!r}; expected one of {CLASS_HEADS}")
        self.r, self.code, self.nbins = num_anchors_per_loc, box_code_size, num_dir_bins
        self.conv_cls = nn.Conv2d(in_channels, self.r if class_head == "anchors" else 1, 1)
        self.conv_box = nn.Conv2d(in_channels, self.r * box_code_size, 1)
        self.conv_dir = nn.Conv2d(in_channels, self.r * num_dir_bins, 1)
        nn.init.constant_(self.conv_cls.bias, -math.log((1 - prior) / prior))
        self.conv_heading = nn.Conv2d(in_channels, self.r, 1) if class_head == "heading" else None

    def forward(self, x: torch.Tensor) -> dict[str, torch.Tensor]:
        b, _, h, w = x.shape
        box = self.conv_box(x).view(b, self.r, self.code, h, w).permute(0, 1, 3, 4, 2).contiguous()
        dirs = self.conv_dir(x).view(b, self.r, self.nbins, h, w).permute(0, 1, 3, 4, 2).contiguous()
        if self.conv_heading is None:
            return {"cls_logits": self.conv_cls(x), "box_preds": box, "dir_logits": dirs}
        objectness, heading = self.conv_cls(x).squeeze(1), self.conv_heading(x)
        return {"cls_logits": heading_factored_logits(objectness, heading), "box_preds": box, "dir_logits": dirs,
                "objectness_logits": objectness, "heading_logits": heading}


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
