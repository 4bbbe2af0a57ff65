"""The seed's two networks: :class:`GradientNet` (gradient, overlap and end maps) and :class:`CrossingDetector`;
and the tracing pipeline's :class:`RopeNet` (local rope maps).

Importing this package imports torch; ``import perception`` does not.
"""

from perception.nets.detector import CrossingDetector, DetectorConfig, box_iou, decode, nms
from perception.nets.gradient_net import GradientNet, GradientNetConfig, RopeNet

__all__ = [
    "GradientNet",
    "GradientNetConfig",
    "RopeNet",
    "CrossingDetector",
    "DetectorConfig",
    "decode",
    "nms",
    "box_iou",
]
