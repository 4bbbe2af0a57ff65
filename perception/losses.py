"""Losses of the two networks: pure functions, and thin ``nn.Module`` wrappers that document the shapes.

- :func:`weighted_mse`: the gradient map's MSE with rope pixels weighted ``rope_weight`` times the
  background (the red background is most of the image; unweighted, painting everything red is a good
  minimum). The weighted mean is ``sum(w * (p - t)^2) / (C * sum(w))`` with ``w = 1 + (rope_weight - 1) * rope``.
- :func:`soft_margin`: the seed's one-rope overlap loss, ``mean(log(1 + exp(-y * x)))`` with targets
  ``y = +-1``; ``sigmoid(x)`` is then the overlap probability.
- :func:`sigmoid_mse`: the seed's two-rope overlap loss, ``mean((sigmoid(x) - t)^2)`` with ``t`` in {0, 1}.
  Both overlap losses take a ``pos_weight``: overlap pixels are ~0.1% of an image, so the shipped models
  weight them 20 times in the mean (``pos_weight=1`` is the seed's loss exactly).
- :func:`focal_loss`: sigmoid focal loss (Lin et al. 2017) for the sparse end heatmap and the detector's
  objectness; ``gamma = 0`` and ``alpha = None`` give plain BCE.
- :func:`giou_loss`: ``1 - GIoU`` of matched xyxy boxes.
"""

from __future__ import annotations

import torch
from torch import nn
from torch.nn import functional as F

__all__ = [
    "weighted_mse",
    "soft_margin",
    "sigmoid_mse",
    "focal_loss",
    "giou_loss",
    "detector_targets",
    "detector_loss",
    "WeightedMSELoss",
    "SoftMarginOverlapLoss",
    "SigmoidMSELoss",
    "FocalLoss",
    "GIoULoss",
]


def _same_shape(a: torch.Tensor, b: torch.Tensor, what: str) -> None:
    if a.shape != b.shape:
        raise ValueError(f"{what}: prediction {tuple(a.shape)} and target {tuple(b.shape)} must have the same shape")


def weighted_mse(
    pred: torch.Tensor, target: torch.Tensor, rope: torch.Tensor, rope_weight: float = 10.0
) -> torch.Tensor:
    """MSE of ``pred`` and ``target`` (N, C, H, W) with pixels where ``rope`` (N, 1, H, W) is 1 weighted
    ``rope_weight`` times the others (see the module docstring for the formula)."""
    _same_shape(pred, target, "weighted_mse")
    if rope.shape != pred.shape[:1] + (1,) + pred.shape[2:]:
        raise ValueError(f"weighted_mse: rope mask must have shape (N, 1, H, W), got {tuple(rope.shape)}")
    w = 1.0 + (rope_weight - 1.0) * rope.to(pred.dtype)
    return (w * (pred - target) ** 2).sum() / (pred.shape[1] * w.sum())


def _weighted_mean(loss: torch.Tensor, t: torch.Tensor, pos_weight: float) -> torch.Tensor:
    if pos_weight == 1.0:
        return loss.mean()
    w = 1.0 + (pos_weight - 1.0) * t
    return (w * loss).sum() / w.sum()


def soft_margin(logits: torch.Tensor, target01: torch.Tensor, pos_weight: float = 1.0) -> torch.Tensor:
    """The seed's SoftMarginLoss on logits (N, 1, H, W) against 0/1 targets, mapped to -1/+1.

    ``pos_weight`` > 1 weights the positive pixels that many times in the mean (1: the seed's loss)."""
    _same_shape(logits, target01, "soft_margin")
    t = target01.to(logits.dtype)
    return _weighted_mean(F.soft_margin_loss(logits, 2.0 * t - 1.0, reduction="none"), t, pos_weight)


def sigmoid_mse(logits: torch.Tensor, target01: torch.Tensor, pos_weight: float = 1.0) -> torch.Tensor:
    """The seed's MSELoss between ``sigmoid(logits)`` (N, 1, H, W) and 0/1 targets; ``pos_weight`` as in
    :func:`soft_margin`."""
    _same_shape(logits, target01, "sigmoid_mse")
    t = target01.to(logits.dtype)
    return _weighted_mean((torch.sigmoid(logits) - t) ** 2, t, pos_weight)


def focal_loss(
    logits: torch.Tensor,
    target01: torch.Tensor,
    *,
    gamma: float = 2.0,
    alpha: float | None = 0.25,
    mask: torch.Tensor | None = None,
    normalizer: float | torch.Tensor | None = None,
) -> torch.Tensor:
    """Sigmoid focal loss, summed over the elements where ``mask`` is 1 and divided by ``normalizer``
    (default: the number of positives, at least 1). Any shape; ``target01`` as ``logits``."""
    _same_shape(logits, target01, "focal_loss")
    t = target01.to(logits.dtype)
    p = torch.sigmoid(logits)
    ce = F.binary_cross_entropy_with_logits(logits, t, reduction="none")
    p_t = p * t + (1 - p) * (1 - t)
    loss = ce * (1 - p_t) ** gamma
    if alpha is not None:
        loss = loss * (alpha * t + (1 - alpha) * (1 - t))
    if mask is not None:
        loss = loss * mask.to(logits.dtype)
    if normalizer is None:
        normalizer = t.sum().clamp(min=1.0)
    return loss.sum() / normalizer


def giou_loss(pred: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    """Mean ``1 - GIoU`` of matched boxes ``pred`` and ``target`` (n, 4) as xyxy; 0 for n = 0."""
    _same_shape(pred, target, "giou_loss")
    if pred.numel() == 0:
        return pred.sum()
    lt = torch.maximum(pred[:, :2], target[:, :2])
    rb = torch.minimum(pred[:, 2:], target[:, 2:])
    inter = (rb - lt).clamp(min=0).prod(-1)
    area_p = (pred[:, 2:] - pred[:, :2]).clamp(min=0).prod(-1)
    area_t = (target[:, 2:] - target[:, :2]).clamp(min=0).prod(-1)
    union = area_p + area_t - inter
    iou = inter / union.clamp(min=1e-9)
    hull = (torch.maximum(pred[:, 2:], target[:, 2:]) - torch.minimum(pred[:, :2], target[:, :2])).prod(-1)
    giou = iou - (hull - union) / hull.clamp(min=1e-9)
    return (1.0 - giou).mean()


class WeightedMSELoss(nn.Module):
    """:func:`weighted_mse`. pred, target (N, C, H, W) in [0, 1]; rope (N, 1, H, W) 0/1 -> scalar."""

    def __init__(self, rope_weight: float = 10.0) -> None:
        super().__init__()
        self.rope_weight = rope_weight

    def forward(self, pred: torch.Tensor, target: torch.Tensor, rope: torch.Tensor) -> torch.Tensor:
        return weighted_mse(pred, target, rope, self.rope_weight)


class SoftMarginOverlapLoss(nn.Module):
    """:func:`soft_margin`. logits (N, 1, H, W), target (N, 1, H, W) 0/1 -> scalar."""

    def forward(self, logits: torch.Tensor, target01: torch.Tensor) -> torch.Tensor:
        return soft_margin(logits, target01)


class SigmoidMSELoss(nn.Module):
    """:func:`sigmoid_mse`. logits (N, 1, H, W), target (N, 1, H, W) 0/1 -> scalar."""

    def forward(self, logits: torch.Tensor, target01: torch.Tensor) -> torch.Tensor:
        return sigmoid_mse(logits, target01)


class FocalLoss(nn.Module):
    """:func:`focal_loss`. logits and target01 of one shape -> scalar."""

    def __init__(self, gamma: float = 2.0, alpha: float | None = 0.25) -> None:
        super().__init__()
        self.gamma, self.alpha = gamma, alpha

    def forward(self, logits: torch.Tensor, target01: torch.Tensor) -> torch.Tensor:
        return focal_loss(logits, target01, gamma=self.gamma, alpha=self.alpha)


class GIoULoss(nn.Module):
    """:func:`giou_loss`. pred, target (n, 4) xyxy pixels -> scalar."""

    def forward(self, pred: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
        return giou_loss(pred, target)


def detector_targets(
    boxes: list[torch.Tensor], grid: tuple[int, int], stride: int
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]:
    """Assign ground-truth xyxy boxes (a list of (n_i, 4) tensors, pixels) to a ``grid`` (h, w) of cells.

    The cell holding a box's centre is positive; its 8 neighbours are left out of the objectness loss (they
    see the same crossing, and NMS removes their boxes). Returns ``objectness`` (N, h, w) 0/1, ``weight``
    (N, h, w) 0/1 (cells counted in the objectness loss), ``index`` (k, 3) (image, row, col) of the positive
    cells and ``matched`` (k, 4), the box each positive cell must predict.
    """
    h, w = grid
    n = len(boxes)
    obj = torch.zeros(n, h, w)
    weight = torch.ones(n, h, w)
    index, matched = [], []
    for i, b in enumerate(boxes):
        if b.numel() == 0:
            continue
        c = (b[:, :2] + b[:, 2:]) / 2
        cols = (c[:, 0] / stride).floor().long().clamp(0, w - 1)
        rows = (c[:, 1] / stride).floor().long().clamp(0, h - 1)
        for r, col, box in zip(rows.tolist(), cols.tolist(), b):
            weight[i, max(r - 1, 0) : r + 2, max(col - 1, 0) : col + 2] = 0.0
            index.append((i, r, col))
            matched.append(box)
    for i, r, col in index:
        obj[i, r, col] = 1.0
        weight[i, r, col] = 1.0
    idx = torch.tensor(index, dtype=torch.long).reshape(-1, 3)
    return obj, weight, idx, torch.stack(matched) if matched else torch.zeros(0, 4)


def detector_loss(
    raw: torch.Tensor, boxes: list[torch.Tensor], anchor: float, *, box_weight: float = 2.0
) -> tuple[torch.Tensor, dict[str, float]]:
    """The detector's loss on a raw grid (N, 5, h, w) against per-image xyxy boxes: focal loss on the
    objectness (normalised by the number of crossings) plus ``box_weight`` times (GIoU loss + L1 on the
    log sizes) at the positive cells. Returns the loss and its parts as floats."""
    from perception.nets.detector import STRIDE, grid_boxes

    if raw.ndim != 4 or raw.shape[1] != 5 or len(boxes) != raw.shape[0]:
        raise ValueError(f"expected a raw grid (N, 5, h, w) and N box tensors, got {tuple(raw.shape)}, {len(boxes)}")
    n, _, h, w = raw.shape
    obj, weight, idx, matched = detector_targets(boxes, (h, w), STRIDE)
    k = max(len(idx), 1)
    l_obj = focal_loss(raw[:, 0], obj, mask=weight, normalizer=float(k))
    if len(idx):
        pred = grid_boxes(raw, anchor).view(n, h, w, 4)[idx[:, 0], idx[:, 1], idx[:, 2]]
        l_giou = giou_loss(pred, matched)
        t_size = torch.log(((matched[:, 2:] - matched[:, :2]).clamp(min=1.0)) / anchor)
        p_size = raw[idx[:, 0], 3:5, idx[:, 1], idx[:, 2]]
        l_size = F.l1_loss(p_size, t_size)
    else:
        l_giou = l_size = raw.sum() * 0.0
    loss = l_obj + box_weight * (l_giou + l_size)
    return loss, {"objectness": l_obj.item(), "giou": l_giou.item(), "size": l_size.item()}


def rope_maps_loss(
    out: dict[str, torch.Tensor],
    batch: dict[str, torch.Tensor],
    *,
    crossing_weight: float = 4.0,
    w_direction: float = 2.0,
) -> tuple[torch.Tensor, dict[str, float]]:
    """The tracing network's loss: BCE on the rope map, MSE on the direction map over the true rope pixels
    (``1 + crossing_weight`` times heavier inside overlaps, where it decides over/under), focal losses on the
    overlap and end maps. Returns the total and its parts."""
    l_rope = F.binary_cross_entropy_with_logits(out["rope"], batch["rope"])
    target = batch["direction"]
    valid = (target.norm(dim=1, keepdim=True) > 0.5).to(target.dtype)
    weight = valid * (1.0 + crossing_weight * batch["overlap"])
    err = ((out["direction"] - target) ** 2).sum(dim=1, keepdim=True)
    l_dir = (err * weight).sum() / weight.sum().clamp(min=1.0)
    # crops often hold no overlap or end at all: normalise by at least 1 per 1000 pixels, not by the
    # positives alone, or one such batch blows the loss up
    floor = batch["rope"].numel() / 1000.0
    l_over = focal_loss(out["overlap"], batch["overlap"], normalizer=batch["overlap"].sum().clamp(min=floor))
    l_ends = focal_loss(out["ends"], batch["ends"], normalizer=batch["ends"].sum().clamp(min=floor))
    total = l_rope + w_direction * l_dir + l_over + l_ends
    return total, {"rope": l_rope.item(), "direction": l_dir.item(), "overlap": l_over.item(), "ends": l_ends.item()}
