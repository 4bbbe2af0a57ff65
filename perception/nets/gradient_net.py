"""Network 1: a compact U-Net from a colour image to the seed's gradient map, an overlap map and a rope-end map.

Encoder (stride-2 stages), a light decoder (upsample, 1x1 projection, add the skip, one 3x3 conv) and a
1x1 head behind one ``forward``. The image is first reduced by ``internal_scale`` (area average), the net
runs at that resolution, and its outputs are upsampled (bilinear) back to the input size. Two coordinate
channels (x, y in [-1, 1]) join the image, since the seed's colour ramp runs from the rope end nearer the
left edge, and a global-pooling branch at the bottleneck gives every pixel a view of the whole image.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import torch
from torch import nn
from torch.nn import functional as F

from perception.nets.layers import NORMS, ConvNormAct, DownStage, UpStage, coord_channels

__all__ = ["GradientNetConfig", "GradientNet", "RopeNet", "check_image_batch"]


def check_image_batch(x: torch.Tensor, multiple: int) -> None:
    """Raise ValueError unless ``x`` is a float batch (N, 3, H, W) with H and W multiples of ``multiple``."""
    if not isinstance(x, torch.Tensor) or x.ndim != 4 or x.shape[1] != 3:
        shape = tuple(x.shape) if isinstance(x, torch.Tensor) else type(x).__name__
        raise ValueError(f"expected an image batch of shape (N, 3, H, W), got {shape}; add a batch axis with x[None]")
    if not x.is_floating_point():
        raise ValueError(f"expected float pixels in [0, 1], got dtype {x.dtype}; divide uint8 images by 255")
    h, w = x.shape[-2:]
    if h % multiple or w % multiple:
        ph, pw = -h % multiple, -w % multiple
        raise ValueError(
            f"image height and width must be multiples of {multiple}, got {h} x {w}; pad by {ph} rows and {pw} columns"
        )


@dataclass(frozen=True)
class GradientNetConfig:
    """The constructor arguments of :class:`GradientNet`, flat and JSON-serialisable."""

    base_width: int = 16
    depth: int = 4
    norm: str = "batch"
    internal_scale: int = 2
    coords: bool = True

    def __post_init__(self) -> None:
        if not (isinstance(self.base_width, int) and self.base_width >= 4):
            raise ValueError(f"base_width must be an integer >= 4, got {self.base_width!r}")
        if not (isinstance(self.depth, int) and 2 <= self.depth <= 6):
            raise ValueError(f"depth must be an integer in 2..6, got {self.depth!r}")
        if self.norm not in NORMS:
            raise ValueError(f"norm must be one of {NORMS}, got {self.norm!r}")
        if self.internal_scale not in (1, 2, 4):
            raise ValueError(f"internal_scale must be 1, 2 or 4, got {self.internal_scale!r}")


class GradientNet(nn.Module):
    """Image (N, 3, H, W) float RGB in [0, 1] -> dict of full-size maps.

    - ``"gradient"`` (N, 3, H, W): the gradient map as RGB in [0, 1] (sigmoid; multiply by 255 for uint8);
    - ``"overlap"`` (N, 1, H, W): logit that two rope passages overlap at the pixel;
    - ``"ends"`` (N, 1, H, W): logit of the rope-end heatmap (discs at in-view rope ends).

    H and W must be multiples of ``internal_scale * 2 ** (depth - 1)`` (16 for the defaults; 640 x 320 is).
    """

    OUTPUTS = ("gradient", "overlap", "ends")

    def __init__(
        self,
        base_width: int = 16,
        depth: int = 4,
        norm: str = "batch",
        internal_scale: int = 2,
        coords: bool = True,
    ) -> None:
        super().__init__()
        self.config = GradientNetConfig(base_width, depth, norm, internal_scale, coords)
        widths = [base_width * min(2**i, 8) for i in range(depth)]
        self.stem = nn.Sequential(
            ConvNormAct(3 + (2 if coords else 0), widths[0], norm=norm), ConvNormAct(widths[0], widths[0], norm=norm)
        )
        self.down = nn.ModuleList(DownStage(widths[i], widths[i + 1], blocks=1, norm=norm) for i in range(depth - 1))
        self.context = nn.Sequential(nn.AdaptiveAvgPool2d(1), nn.Conv2d(widths[-1], widths[-1], 1), nn.ReLU())
        self.up = nn.ModuleList(UpStage(widths[i + 1], widths[i], norm=norm) for i in reversed(range(depth - 1)))
        self.head = nn.Conv2d(widths[0], 5, 1)
        with torch.no_grad():  # overlaps and rope ends are rare: start their logits low (focal-loss prior)
            self.head.bias[3:].fill_(-4.0)

    @property
    def multiple(self) -> int:
        """What the input height and width must be multiples of."""
        return self.config.internal_scale * 2 ** (self.config.depth - 1)

    def config_dict(self) -> dict:
        """The constructor arguments as a JSON-ready dict: ``GradientNet(**net.config_dict())`` rebuilds it."""
        return asdict(self.config)

    def logits(self, x: torch.Tensor) -> torch.Tensor:
        """The head's five raw channels (N, 5, H, W) at the input's size."""
        check_image_batch(x, self.multiple)
        size = x.shape[-2:]
        s = self.config.internal_scale
        h = F.avg_pool2d(x, s) if s > 1 else x
        h = (h - 0.5) / 0.25
        if self.config.coords:
            h = torch.cat([h, coord_channels(h)], dim=1)
        skips = [self.stem(h)]
        for stage in self.down:
            skips.append(stage(skips[-1]))
        y = skips.pop()
        y = y + self.context(y)
        for stage in self.up:
            y = stage(y, skips.pop())
        out = self.head(y)
        if s > 1:
            out = F.interpolate(out, size=size, mode="bilinear", align_corners=False)
        return out

    def forward(self, x: torch.Tensor) -> dict[str, torch.Tensor]:
        out = self.logits(x)
        return {"gradient": torch.sigmoid(out[:, :3]), "overlap": out[:, 3:4], "ends": out[:, 4:5]}


class RopeNet(GradientNet):
    """Network 1 of the tracing pipeline: the same U-Net, predicting the local maps of
    :mod:`perception.rope_maps` instead of the seed's gradient map. Image (N, 3, H, W) -> dict of
    full-size maps:

    - ``"rope"`` (N, 1, H, W): logit that the pixel shows rope;
    - ``"direction"`` (N, 2, H, W): ``(cos 2φ, sin 2φ)`` of the top rope (tanh, in [-1, 1]);
    - ``"overlap"`` and ``"ends"`` (N, 1, H, W): logits, as in :class:`GradientNet`.

    Every target is local, so no coordinate channels by default, and it can be trained on crops.
    """

    OUTPUTS = ("rope", "direction", "overlap", "ends")

    def __init__(
        self,
        base_width: int = 8,
        depth: int = 4,
        norm: str = "batch",
        internal_scale: int = 2,
        coords: bool = False,
    ) -> None:
        super().__init__(base_width, depth, norm, internal_scale, coords)
        with torch.no_grad():
            self.head.bias[0].fill_(-2.0)  # most pixels are not rope
            self.head.bias[1:3].zero_()

    def forward(self, x: torch.Tensor) -> dict[str, torch.Tensor]:
        out = self.logits(x)
        return {"rope": out[:, :1], "direction": torch.tanh(out[:, 1:3]), "overlap": out[:, 3:4], "ends": out[:, 4:5]}
