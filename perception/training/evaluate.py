"""Validation metrics of the networks on a data folder.

Rope-maps models (the tracing pipeline): see :func:`evaluate_rope`. Gradient models: ``gradient_mae``
(mean absolute error of the gradient map in 0..255 units over the true rope pixels), ``rope_iou`` (the
predicted rope, pixels the map does not paint red by :func:`perception.encoding.rope_pixels`, against
mask > 0), ``overlap_iou`` (sigmoid > 0.5 against the
overlap map), ``ends_iou`` and ``ends_count_accuracy`` (share of images whose number of end blobs,
sigmoid > 0.5, equals the true number). Detectors: ``precision`` and ``recall`` at IoU >= 0.5 (greedy
matching, best score first) at the model's confidence threshold, and ``f1``.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import torch

from perception.encoding import rope_pixels
from perception.errors import PerceptionError
from perception.models import rope_maps_of

__all__ = [
    "evaluate",
    "evaluate_gradient",
    "evaluate_detector",
    "evaluate_rope",
    "match_boxes",
    "tune_threshold",
]


def _count_blobs(binary: np.ndarray) -> int:
    import cv2

    return int(cv2.connectedComponents(binary.astype(np.uint8), connectivity=8)[0]) - 1


def _iou(inter: float, union: float) -> float:
    return inter / union if union > 0 else 1.0


@torch.inference_mode()
def evaluate_rope(
    net: torch.nn.Module, source: Any, ids: Sequence[str] | None = None, decoder: dict[str, Any] | None = None
) -> dict[str, float]:
    """Metrics of a rope-maps net on whole images: ``rope_iou``, ``direction_error`` (mean angle in degrees
    between the predicted and true direction over true rope pixels), ``overlap_iou``, ``ends_iou``, and
    ``exact``: the share of images whose traced diagram (:class:`~perception.tracer.TraceDecoder` with the
    settings ``decoder``) equals the true one up to relabelling."""
    from perception.rope_maps import RopeMaps
    from perception.tracer import TraceDecoder

    was_training = net.training
    net.eval()
    decoder = TraceDecoder(**(decoder or {}))
    sums = {"rope": [0.0, 0.0], "overlap": [0.0, 0.0], "ends": [0.0, 0.0]}
    angle_sum = angle_n = 0.0
    exact = 0
    ids = list(source.ids if ids is None else ids)
    for sid in ids:
        s = source.sample(sid, gradient=False)  # rope maps need no gradient map (sim folders have none)
        scene = source.scene(sid)
        truth = RopeMaps.from_truth(scene, s.mask, s.overlap, s.ends)
        x = torch.from_numpy(np.ascontiguousarray(s.image)).permute(2, 0, 1)[None].float() / 255.0
        maps = rope_maps_of(net(x))
        for k in sums:
            p, t = getattr(maps, k) > 0.5, getattr(truth, k) > 0.5
            sums[k][0] += float((p & t).sum())
            sums[k][1] += float((p | t).sum())
        valid = np.linalg.norm(truth.direction, axis=-1) > 0.5
        a = np.arctan2(maps.direction[..., 1], maps.direction[..., 0])
        b = np.arctan2(truth.direction[..., 1], truth.direction[..., 0])
        diff = np.abs((a - b + np.pi) % (2 * np.pi) - np.pi) / 2.0  # doubled angles: halve the difference
        angle_sum += float(np.degrees(diff[valid]).sum())
        angle_n += float(valid.sum())
        result = decoder(maps)
        exact += result.scene is not None and result.scene.diagram.canonical() == scene.diagram.canonical()
    net.train(was_training)
    n = max(1, len(ids))
    return {
        "rope_iou": _iou(*sums["rope"]),
        "direction_error": angle_sum / max(1.0, angle_n),
        "overlap_iou": _iou(*sums["overlap"]),
        "ends_iou": _iou(*sums["ends"]),
        "exact": exact / n,
    }


@torch.inference_mode()
def evaluate_gradient(net: torch.nn.Module, source: Any, ids: Sequence[str] | None = None) -> dict[str, float]:
    """Metrics of a gradient net (in eval mode while measured) on the samples ``ids`` of ``source``."""
    was_training = net.training
    net.eval()
    err_sum = rope_n = 0.0
    sums = {"rope": [0.0, 0.0], "overlap": [0.0, 0.0], "ends": [0.0, 0.0]}
    counts_ok = 0
    ids = list(source.ids if ids is None else ids)
    for sid in ids:
        s = source.sample(sid)
        x = torch.from_numpy(np.ascontiguousarray(s.image)).permute(2, 0, 1)[None].float() / 255.0
        out = net(x)
        grad = out["gradient"][0].permute(1, 2, 0).numpy() * 255.0
        rope_true = np.asarray(s.mask) > 0
        err_sum += float(np.abs(grad - np.asarray(s.gradient, dtype=np.float32))[rope_true].sum()) / 3.0
        rope_n += float(rope_true.sum())
        pairs = {
            "rope": (rope_pixels(np.rint(grad).astype(np.uint8)), rope_true),
            "overlap": (torch.sigmoid(out["overlap"][0, 0]).numpy() > 0.5, np.asarray(s.overlap) > 127),
            "ends": (torch.sigmoid(out["ends"][0, 0]).numpy() > 0.5, np.asarray(s.ends) > 127),
        }
        for k, (p, t) in pairs.items():
            sums[k][0] += float((p & t).sum())
            sums[k][1] += float((p | t).sum())
        counts_ok += _count_blobs(pairs["ends"][0]) == _count_blobs(pairs["ends"][1])
    net.train(was_training)
    return {
        "gradient_mae": err_sum / max(rope_n, 1.0),
        "rope_iou": _iou(*sums["rope"]),
        "overlap_iou": _iou(*sums["overlap"]),
        "ends_iou": _iou(*sums["ends"]),
        "ends_count_accuracy": counts_ok / max(len(ids), 1),
        "images": float(len(ids)),
    }


def match_boxes(pred: np.ndarray, truth: np.ndarray, iou_threshold: float = 0.5) -> int:
    """The number of true positives: predictions (n, 4) in score order matched greedily to distinct true
    boxes (m, 4) with IoU >= ``iou_threshold``."""
    from perception.nets.detector import box_iou

    if len(pred) == 0 or len(truth) == 0:
        return 0
    iou = box_iou(torch.as_tensor(pred, dtype=torch.float32), torch.as_tensor(truth, dtype=torch.float32)).numpy()
    used = np.zeros(len(truth), dtype=bool)
    tp = 0
    for row in iou:
        row = np.where(used, -1.0, row)
        j = int(np.argmax(row))
        if row[j] >= iou_threshold:
            used[j] = True
            tp += 1
    return tp


@torch.inference_mode()
def evaluate_detector(
    net: torch.nn.Module, source: Any, ids: Sequence[str] | None = None, *, conf_threshold: float = 0.3
) -> dict[str, float]:
    """Precision, recall and F1 at IoU >= 0.5 of a detector net on the samples ``ids`` of ``source``."""
    from perception.nets.detector import decode

    was_training = net.training
    net.eval()
    tp = n_pred = n_true = 0
    ids = list(source.ids if ids is None else ids)
    for sid in ids:
        s = source.sample(sid)
        x = torch.from_numpy(np.ascontiguousarray(s.image)).permute(2, 0, 1)[None].float() / 255.0
        ((boxes, _),) = decode(net(x), net.config.anchor, conf_threshold=conf_threshold)
        truth = np.asarray(s.boxes, dtype=float).reshape(-1, 4)
        tp += match_boxes(boxes.numpy(), truth)
        n_pred += len(boxes)
        n_true += len(truth)
    net.train(was_training)
    precision = tp / n_pred if n_pred else 1.0
    recall = tp / n_true if n_true else 1.0
    f1 = 2 * precision * recall / (precision + recall) if precision + recall else 0.0
    return {"precision": precision, "recall": recall, "f1": f1, "crossings": float(n_true), "images": float(len(ids))}


#: the tracing decoder's settings :func:`tune_tracer` tries (every combination): the thresholds on the rope and
#: end maps and the closing of the rope mask. (Session 14: the end map's threshold joined the grid, which had
#: tried ``threshold`` 0.4 and ``close`` 5, never best, and ``min_rope_prob`` 0.8, never better than 0.)
TRACER_GRID = {
    "threshold": (0.5, 0.6, 0.7, 0.8),
    "end_threshold": (0.3, 0.5, 0.7),
    "close": (0, 3),
}


@torch.inference_mode()
def tune_tracer(
    net: torch.nn.Module,
    source: Any,
    ids: Sequence[str] | None = None,
    grid: dict[str, Sequence] | None = None,
    *,
    told: bool = False,
) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """The :class:`~perception.tracer.TraceDecoder` settings of most exact diagrams on the samples ``ids``
    (ties: the earlier setting in the grid), and the exact count of every setting tried. The net runs once
    per image; each setting decodes its maps again. ``told``: each decode is told the image's true rope
    count (``ropes=``), as the robot loop's decoder is, so the settings are the best for that use."""
    import itertools

    from perception.tracer import TraceDecoder

    grid = dict(TRACER_GRID if grid is None else grid)
    names = list(grid)
    settings = [dict(zip(names, values)) for values in itertools.product(*(grid[k] for k in names))]
    was_training = net.training
    net.eval()
    scores = [0] * len(settings)
    ids = list(source.ids if ids is None else ids)
    for sid in ids:
        s = source.sample(sid, gradient=False)
        scene = source.scene(sid)
        truth, ropes = scene.diagram.canonical(), (len(scene.ropes) if told else None)
        x = torch.from_numpy(np.ascontiguousarray(s.image)).permute(2, 0, 1)[None].float() / 255.0
        maps = rope_maps_of(net(x))
        for k, setting in enumerate(settings):
            result = TraceDecoder(**setting)(maps, ropes=ropes)
            scores[k] += result.scene is not None and result.scene.diagram.canonical() == truth
    net.train(was_training)
    best = max(range(len(settings)), key=lambda k: (scores[k], -k))
    table = [
        {**st, "exact": sc, "images": len(ids), **({"told": True} if told else {})} for st, sc in zip(settings, scores)
    ]
    return settings[best], table


def retune_tracer(
    weights: str | Path, data_dirs: Sequence[str | Path], *, limit: int | None = None, told: bool = False
) -> dict[str, Any]:
    """Tune the tracing decoder for a rope-maps weights file on validation folders and write the result
    into its JSON config (``decoder``, ``decoder_by_setting``, and ``metrics`` with those settings), as a
    training run does at its end; ``told`` as in :func:`tune_tracer` (for the robot loop's weights).
    Returns the settings chosen."""
    import json

    from perception.models import load_model
    from perception.training.data import open_source
    from perception.training.train import ConcatSource

    weights = Path(weights)
    model = load_model(weights)
    if model.config["kind"] != "rope":
        raise PerceptionError(f"{weights} holds a {model.config['kind']} model, not a rope-maps model")
    source = ConcatSource([open_source(d) for d in data_dirs])
    ids = source.ids[:limit] if limit else source.ids
    best, table = tune_tracer(model.net, source, ids, told=told)
    cfg_path = weights.with_suffix(".json")
    cfg = json.loads(cfg_path.read_text())
    cfg["decoder"], cfg["decoder_by_setting"] = best, table
    cfg["metrics"] = {k: round(v, 5) for k, v in evaluate_rope(model.net, source, ids, best).items()}
    cfg_path.write_text(json.dumps(cfg, indent=2) + "\n")
    return best


@torch.inference_mode()
def tune_threshold(
    net: torch.nn.Module, source: Any, ids: Sequence[str] | None = None, thresholds: Sequence[float] | None = None
) -> tuple[float, dict[float, float]]:
    """The confidence threshold of best F1 (IoU >= 0.5) on the samples ``ids``, and the F1 at each one tried.

    The net runs once per image: NMS over the boxes above ``t`` keeps exactly the boxes above ``t`` that NMS
    at a lower threshold keeps (a box is only ever suppressed by better-scored ones).
    """
    from perception.nets.detector import decode

    thresholds = sorted(thresholds or [0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.4, 0.5, 0.6])
    was_training = net.training
    net.eval()
    tp = dict.fromkeys(thresholds, 0)
    n_pred = dict.fromkeys(thresholds, 0)
    n_true = 0
    for sid in list(source.ids if ids is None else ids):
        s = source.sample(sid)
        x = torch.from_numpy(np.ascontiguousarray(s.image)).permute(2, 0, 1)[None].float() / 255.0
        ((boxes, conf),) = decode(net(x), net.config.anchor, conf_threshold=thresholds[0])
        truth = np.asarray(s.boxes, dtype=float).reshape(-1, 4)
        n_true += len(truth)
        for t in thresholds:
            keep = (conf >= t).numpy()
            tp[t] += match_boxes(boxes.numpy()[keep], truth)
            n_pred[t] += int(keep.sum())
    net.train(was_training)
    f1 = {}
    for t in thresholds:
        p = tp[t] / n_pred[t] if n_pred[t] else 1.0
        r = tp[t] / n_true if n_true else 1.0
        f1[t] = 2 * p * r / (p + r) if p + r else 0.0
    best = max(thresholds, key=lambda t: (f1[t], t))
    return best, f1


def evaluate(weights: str | Path, data_dir: str | Path, *, limit: int | None = None) -> dict[str, float]:
    """The metrics of the model in ``weights`` (its kind read from the config beside it) on ``data_dir``,
    over its first ``limit`` samples (all by default)."""
    from perception.models import load_model
    from perception.training.data import open_source

    model = load_model(weights)
    source = open_source(data_dir)
    ids = list(source.ids)[:limit] if limit else None
    if model.config["kind"] == "gradient":
        return evaluate_gradient(model.net, source, ids)
    if model.config["kind"] == "rope":
        return evaluate_rope(model.net, source, ids, model.config.get("decoder"))
    return evaluate_detector(model.net, source, ids, conf_threshold=model.conf_threshold)
