"""The shipped models: the trained networks in ``perception/weights/`` behind the plug-in protocols.

``load_gradient_model(1)`` / ``load_gradient_model(2)`` return a :class:`GradientModel` (a
:class:`~perception.protocols.GradientMapper`: image -> :class:`~perception.protocols.GradientOutput`),
``load_detector()`` a :class:`DetectorModel` (a :class:`~perception.protocols.CrossingDetector`: image ->
list of :class:`~perception.protocols.Box`). Each weights file ``NAME.pt`` (a float16 state dict) has its
config ``NAME.json`` beside it; a missing or corrupt file, or a config that does not fit, raises
:class:`~perception.errors.WeightsError`.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from perception.errors import ImageError, WeightsError

__all__ = [
    "WEIGHTS_DIR",
    "SCHEMA",
    "GradientModel",
    "DetectorModel",
    "RopeModel",
    "load_rope_model",
    "rope_maps_of",
    "load_gradient_model",
    "load_detector",
    "load_model",
    "read_config",
    "save_weights",
    "default_path",
]

WEIGHTS_DIR = Path(__file__).resolve().parent / "weights"
SCHEMA = "untangle.weights/1"


def default_path(kind: str, ropes: int | None = None) -> Path:
    """Where the shipped weights of ``kind`` ("gradient" with ``ropes`` 1 or 2, "detector" or "rope") live."""
    return WEIGHTS_DIR / (f"gradient-{ropes}rope.pt" if kind == "gradient" else f"{kind}.pt")


def read_config(path: str | Path) -> dict[str, Any]:
    """The JSON config beside a weights file (``NAME.json`` for ``NAME.pt``), checked for its schema."""
    cfg_path = Path(path).with_suffix(".json")
    if not cfg_path.exists():
        raise WeightsError(f"no config {cfg_path} beside the weights {path}")
    try:
        cfg = json.loads(cfg_path.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        raise WeightsError(f"{cfg_path} is not a readable JSON config: {e}") from e
    if not isinstance(cfg, dict) or cfg.get("schema") != SCHEMA:
        raise WeightsError(
            f"{cfg_path}: expected schema {SCHEMA!r}, got {cfg.get('schema') if isinstance(cfg, dict) else cfg!r}"
        )
    if cfg.get("kind") not in ("gradient", "detector", "rope") or not isinstance(cfg.get("architecture"), dict):
        raise WeightsError(f"{cfg_path}: needs 'kind' (gradient, detector or rope) and an 'architecture' object")
    return cfg


def _build(cfg: dict[str, Any], where: Path):
    from perception.nets import CrossingDetector, GradientNet, RopeNet

    cls = {"gradient": GradientNet, "detector": CrossingDetector, "rope": RopeNet}[cfg["kind"]]
    try:
        return cls(**cfg["architecture"])
    except (TypeError, ValueError) as e:
        raise WeightsError(
            f"{where.with_suffix('.json')}: architecture {cfg['architecture']} does not fit {cls.__name__}: {e}"
        ) from e


def _load_net(path: Path, cfg: dict[str, Any]):
    import torch

    if not path.exists():
        raise WeightsError(f"no weights file {path}; train one with `python -m perception train` (docs/training.md)")
    net = _build(cfg, path)
    try:
        state = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as e:  # torch raises RuntimeError, EOFError, UnpicklingError, zipfile errors...
        raise WeightsError(f"{path} is not a readable weights file ({type(e).__name__}: {e})") from e
    if not isinstance(state, dict):
        raise WeightsError(f"{path} holds a {type(state).__name__}, not a state dict")
    try:
        net.load_state_dict({k: v.float() if v.is_floating_point() else v for k, v in state.items()})
    except (RuntimeError, AttributeError) as e:
        raise WeightsError(f"{path} does not match its config {path.with_suffix('.json')}: {str(e)[:300]}") from e
    net.eval()
    return net


def save_weights(net, path: str | Path, config: dict[str, Any], *, half: bool = True) -> Path:
    """Write ``net``'s state dict (float16 when ``half``) to ``path`` and ``config`` (plus schema, kind's
    architecture and dtype) to ``path`` with suffix .json. Returns the weights path."""
    import torch

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    state = {k: (v.half() if half and v.is_floating_point() else v).clone() for k, v in net.state_dict().items()}
    torch.save(state, path)
    cfg = {
        "schema": SCHEMA,
        **config,
        "architecture": net.config_dict(),
        "weights_dtype": "float16" if half else "float32",
    }
    path.with_suffix(".json").write_text(json.dumps(cfg, indent=2, sort_keys=False) + "\n")
    return path


def _check_image(image: np.ndarray) -> np.ndarray:
    a = np.asarray(image)
    if a.ndim != 3 or a.shape[2] != 3 or a.dtype != np.uint8:
        raise ImageError(f"expected an (H, W, 3) uint8 RGB image, got shape {a.shape} dtype {a.dtype}")
    return a


def _to_batch(image: np.ndarray, multiple: int):
    """A (1, 3, H', W') float tensor of the image, edge-padded to multiples of ``multiple``."""
    import torch

    a = _check_image(image)
    h, w = a.shape[:2]
    ph, pw = -h % multiple, -w % multiple
    if ph or pw:
        a = np.pad(a, ((0, ph), (0, pw), (0, 0)), mode="edge")
    return torch.from_numpy(np.ascontiguousarray(a)).permute(2, 0, 1)[None].float() / 255.0


class GradientModel:
    """A trained :class:`~perception.nets.GradientNet` as a gradient mapper: image -> GradientOutput."""

    def __init__(self, net, config: dict[str, Any]) -> None:
        self.net, self.config = net, config
        self.ropes = int(config.get("ropes") or 1)

    def __call__(self, image: np.ndarray):
        import torch

        from perception.protocols import GradientOutput

        h, w = _check_image(image).shape[:2]
        with torch.inference_mode():
            out = self.net(_to_batch(image, self.net.multiple))
        grad = (out["gradient"][0, :, :h, :w].permute(1, 2, 0).numpy() * 255.0 + 0.5).clip(0, 255).astype(np.uint8)
        overlap = torch.sigmoid(out["overlap"][0, 0, :h, :w]).numpy().astype(float)
        ends = torch.sigmoid(out["ends"][0, 0, :h, :w]).numpy().astype(float)
        return GradientOutput(gradient=grad, overlap=overlap, ends=ends)


class DetectorModel:
    """A trained :class:`~perception.nets.CrossingDetector` as a crossing detector: image -> list of Box."""

    def __init__(self, net, config: dict[str, Any], *, conf_threshold: float = 0.3, iou_threshold: float = 0.5) -> None:
        self.net, self.config = net, config
        self.conf_threshold, self.iou_threshold = conf_threshold, iou_threshold

    def boxes(self, image: np.ndarray) -> np.ndarray:
        """The detections as an (n, 5) array of ``x0, y0, x1, y1, confidence``, best first, clipped to the image."""
        import torch

        from perception.nets.detector import decode

        h, w = _check_image(image).shape[:2]
        with torch.inference_mode():
            raw = self.net(_to_batch(image, self.net.multiple))
        ((b, c),) = decode(
            raw, self.net.config.anchor, conf_threshold=self.conf_threshold, iou_threshold=self.iou_threshold
        )
        b = b.numpy().astype(float)
        b[:, [0, 2]] = b[:, [0, 2]].clip(0, w)
        b[:, [1, 3]] = b[:, [1, 3]].clip(0, h)
        out = np.concatenate([b, c.numpy().astype(float)[:, None]], axis=1).reshape(-1, 5)
        return out[(out[:, 2] > out[:, 0]) & (out[:, 3] > out[:, 1])]

    def __call__(self, image: np.ndarray) -> list:
        from perception.protocols import boxes_from_array

        return boxes_from_array(self.boxes(image))


def rope_maps_of(out: dict[str, Any], index: int = 0):
    """The :class:`~perception.rope_maps.RopeMaps` of image ``index`` of a :class:`~perception.nets.RopeNet`
    output (a dict of tensors)."""
    import torch

    from perception.rope_maps import RopeMaps

    def prob(name: str) -> np.ndarray:
        return torch.sigmoid(out[name][index, 0]).numpy().astype(np.float32)

    direction = out["direction"][index].permute(1, 2, 0).numpy().astype(np.float32)
    return RopeMaps(prob("rope"), direction, prob("overlap"), prob("ends"))


class RopeModel:
    """A trained :class:`~perception.nets.RopeNet`: image -> :class:`~perception.rope_maps.RopeMaps`."""

    def __init__(self, net, config: dict[str, Any]) -> None:
        self.net, self.config = net, config

    def __call__(self, image: np.ndarray):
        import torch

        h, w = _check_image(image).shape[:2]
        with torch.inference_mode():
            out = self.net(_to_batch(image, self.net.multiple))
        out = {k: v[..., :h, :w] for k, v in out.items()}
        return rope_maps_of(out)


def load_model(path: str | Path) -> GradientModel | DetectorModel | RopeModel:
    """The model of any weights file, by the ``kind`` its config names."""
    import torch

    torch.set_num_threads(min(torch.get_num_threads(), 2))
    path = Path(path)
    cfg = read_config(path)
    net = _load_net(path, cfg)
    if cfg["kind"] == "gradient":
        return GradientModel(net, cfg)
    if cfg["kind"] == "rope":
        return RopeModel(net, cfg)
    return DetectorModel(net, cfg, conf_threshold=float(cfg.get("conf_threshold", 0.3)))


def load_gradient_model(ropes: int, path: str | Path | None = None) -> GradientModel:
    """The gradient-map model for scenes of ``ropes`` (1 or 2) ropes, from ``path`` or the shipped weights."""
    if ropes not in (1, 2):
        raise WeightsError(f"there are gradient models for 1 or 2 ropes, not {ropes!r}")
    path = Path(path) if path is not None else default_path("gradient", ropes)
    cfg = read_config(path)
    if cfg["kind"] != "gradient":
        raise WeightsError(f"{path} holds a {cfg['kind']} model, not a gradient model")
    if cfg.get("ropes") != ropes:
        raise WeightsError(f"{path} was trained for {cfg.get('ropes')} rope(s), not {ropes}")
    return GradientModel(_load_net(path, cfg), cfg)


def load_detector(path: str | Path | None = None, *, conf_threshold: float | None = None) -> DetectorModel:
    """The crossing detector, from ``path`` or the shipped weights; ``conf_threshold`` defaults to the one
    tuned on the validation set and saved in the config (0.3 when there is none)."""
    path = Path(path) if path is not None else default_path("detector")
    cfg = read_config(path)
    if cfg["kind"] != "detector":
        raise WeightsError(f"{path} holds a {cfg['kind']} model, not a detector")
    conf = float(cfg.get("conf_threshold", 0.3)) if conf_threshold is None else conf_threshold
    return DetectorModel(_load_net(path, cfg), cfg, conf_threshold=conf)


def load_rope_model(path: str | Path | None = None) -> RopeModel:
    """The tracing pipeline's rope-maps model, from ``path`` or the shipped weights."""
    path = Path(path) if path is not None else default_path("rope")
    cfg = read_config(path)
    if cfg["kind"] != "rope":
        raise WeightsError(f"{path} holds a {cfg['kind']} model, not a rope-maps model")
    return RopeModel(_load_net(path, cfg), cfg)
