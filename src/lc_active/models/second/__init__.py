"""SECOND on spconv: voxeliser, mean VFE, SpMiddleFHD, RPN, anchor head, targets, losses, post-processing.

Importing this package installs the spconv CPU-backward shim (:mod:`.spconv_compat`).
"""

from . import spconv_compat

spconv_compat.install()

from .anchors import make_anchors  # noqa: E402
from .box_coder import decode_boxes, encode_boxes  # noqa: E402
from .losses import second_loss, sigmoid_focal_loss, smooth_l1  # noqa: E402
from .model import SECOND  # noqa: E402
from .optim import build_optimizer  # noqa: E402
from .postprocess import decode_predictions, nms_from_iou, rotated_nms  # noqa: E402
from .targets import assign_targets  # noqa: E402
from .voxelize import MeanVFE, Voxelizer, grid_size  # noqa: E402

__all__ = [
    "SECOND", "Voxelizer", "MeanVFE", "grid_size", "make_anchors", "encode_boxes", "decode_boxes",
    "assign_targets", "second_loss", "sigmoid_focal_loss", "smooth_l1", "decode_predictions",
    "rotated_nms", "nms_from_iou", "build_optimizer",
]
