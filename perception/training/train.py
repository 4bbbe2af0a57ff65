"""Training of both networks: seeded, checkpointed, resumable to the same result, with a wall-clock budget.

``train(TrainConfig(task="gradient", ropes=1, data=["data/synth-train-1"], out="perception/weights"))``
writes ``gradient-1rope.pt`` (float16 state dict) and ``gradient-1rope.json`` (architecture, training
arguments, data, validation metrics) into ``out`` and returns the weights path.

Determinism: the weights are initialised after ``torch.manual_seed(seed)``; the order of the samples in
epoch ``e`` is a permutation drawn from ``(seed, e)`` and each sample's augmentation from
``(seed, e, index)``, so the batch of step ``s`` depends on nothing but ``s``. A checkpoint holds the model,
the optimiser, the step and the RNG states, so a run resumed from it ends with the same weights as an
uninterrupted one.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np
import torch

from perception.errors import PerceptionError

__all__ = ["TrainConfig", "train", "ConcatSource", "batch_indices", "weights_name"]

TASKS = ("gradient", "detector", "rope")


@dataclass
class TrainConfig:
    """Everything a training run depends on (the JSON config beside the weights records it).

    ``data`` and ``val_data`` are lists of data folders (the detector trains on one- and two-rope folders
    together). ``max_minutes`` stops the run cleanly, after a checkpoint, once that much wall time has passed.
    Loss weights: ``rope_weight`` inside the gradient MSE, ``overlap_pos_weight`` inside the overlap loss,
    then ``w_gradient``, ``w_overlap``, ``w_ends`` on the three terms of the gradient task; ``crossing_weight``
    (rope task) weights the direction error inside overlaps ``1 + crossing_weight`` times. ``crop`` (rope
    task) trains on square crops of that side; ``clip_grad`` clips the gradient norm of each step. ``init``
    names a weights file of the same task and architecture that the run starts from (a fine-tune, e.g. on
    simulated camera images); ``lr_decay="cosine"`` lowers the learning rate from ``lr`` to ``lr / 20`` over
    ``steps`` (None keeps it constant).
    """

    task: str
    data: list[str]
    out: str
    ropes: int = 1
    val_data: list[str] = field(default_factory=list)
    steps: int = 600
    batch: int = 4
    lr: float = 1e-3
    seed: int = 0
    base_width: int = 16
    depth: int = 5
    augment: bool = True
    rope_weight: float = 10.0
    w_gradient: float = 10.0
    w_overlap: float = 1.0
    w_ends: float = 1.0
    overlap_pos_weight: float = 1.0
    crossing_weight: float = 4.0
    checkpoint_every: int = 50
    checkpoint_dir: str | None = None
    resume: bool = False
    max_minutes: float | None = None
    val_samples: int = 32
    val_every: int | None = None
    threads: int = 2
    crop: int | None = None
    clip_grad: float | None = None
    init: str | None = None
    lr_decay: str | None = None
    progress: bool = True
    log_every: int = 25

    def check(self) -> None:
        """Raise PerceptionError naming the first bad field."""
        if self.task not in TASKS:
            raise PerceptionError(f"task must be one of {TASKS}, got {self.task!r}")
        if self.task == "gradient" and self.ropes not in (1, 2):
            raise PerceptionError(f"ropes must be 1 or 2 for the gradient task, got {self.ropes!r}")
        if not self.data:
            raise PerceptionError("no training data folder given")
        for d in [*self.data, *self.val_data]:
            if not (Path(d) / "images").is_dir():
                raise PerceptionError(f"{d} is not a data folder (no images/ in it); make one with perception.synth")
        for name in ("steps", "batch", "checkpoint_every", "threads", "val_samples", "log_every"):
            v = getattr(self, name)
            if not (isinstance(v, int) and v >= (0 if name == "val_samples" else 1)):
                raise PerceptionError(f"{name} must be a positive integer, got {v!r}")
        if not (self.lr > 0 and math.isfinite(self.lr)):
            raise PerceptionError(f"lr must be a positive number, got {self.lr!r}")
        if self.lr_decay not in (None, "cosine"):
            raise PerceptionError(f"lr_decay must be None or 'cosine', got {self.lr_decay!r}")
        if self.init is not None and not Path(self.init).is_file():
            raise PerceptionError(f"init: no weights file {self.init}")
        if self.max_minutes is not None and not self.max_minutes > 0:
            raise PerceptionError(f"max_minutes must be positive, got {self.max_minutes!r}")


def weights_name(config: TrainConfig) -> str:
    """The file stem of a run's weights: ``gradient-1rope``, ``gradient-2rope``, ``detector`` or ``rope``."""
    return f"gradient-{config.ropes}rope" if config.task == "gradient" else config.task


class ConcatSource:
    """Several data sources as one; ids are ``(source index, id)`` pairs."""

    def __init__(self, sources: list[Any]) -> None:
        self.sources = sources
        self.ids = [(k, i) for k, s in enumerate(sources) for i in s.ids]

    def sample(self, sample_id: tuple[int, str], **options: Any) -> Any:
        k, i = sample_id
        return self.sources[k].sample(i, **options)

    def scene(self, sample_id: tuple[int, str]) -> Any:
        """The true scene of a sample, for sources that have one."""
        k, i = sample_id
        return self.sources[k].scene(i)


def batch_indices(step: int, n: int, batch: int, seed: int) -> tuple[int, np.ndarray]:
    """The epoch of ``step`` and the sample indices of its batch (epochs of ``n // batch`` full batches)."""
    per_epoch = n // batch
    if per_epoch < 1:
        raise PerceptionError(f"batch {batch} is larger than the {n} training samples")
    epoch, k = divmod(step, per_epoch)
    perm = np.random.default_rng([seed, 7919, epoch]).permutation(n)
    return epoch, perm[k * batch : (k + 1) * batch]


def cosine_lr(lr: float, step: int, steps: int, floor: float = 0.05) -> float:
    """The learning rate at ``step`` of ``steps`` on a cosine from ``lr`` down to ``floor * lr``."""
    t = min(max(step / max(steps, 1), 0.0), 1.0)
    return lr * (floor + (1 - floor) * 0.5 * (1 + math.cos(math.pi * t)))


def _load_init(net: torch.nn.Module, config: TrainConfig) -> None:
    """Start ``net`` from the weights file ``config.init``, which must hold the same task and architecture."""
    from perception.errors import WeightsError
    from perception.models import read_config

    try:
        cfg = read_config(config.init)
        state = torch.load(config.init, map_location="cpu", weights_only=True)
    except (WeightsError, OSError, RuntimeError, EOFError) as e:
        raise PerceptionError(f"init: cannot read {config.init}: {e}") from e
    if cfg.get("kind") != config.task:
        raise PerceptionError(f"init: {config.init} holds a {cfg.get('kind')!r} model, not a {config.task!r} one")
    mine = net.config_dict() if hasattr(net, "config_dict") else {}
    if cfg["architecture"] != mine:
        raise PerceptionError(f"init: {config.init} has architecture {cfg['architecture']}, this run builds {mine}")
    net.load_state_dict({k: v.float() if v.is_floating_point() else v for k, v in state.items()})


def _build_net(config: TrainConfig) -> torch.nn.Module:
    from perception.nets import CrossingDetector, GradientNet, RopeNet

    if config.task == "rope":
        return RopeNet(base_width=config.base_width, depth=config.depth)
    if config.task == "gradient":
        return GradientNet(base_width=config.base_width, depth=config.depth)
    return CrossingDetector(base_width=config.base_width)


def _loss(config: TrainConfig, net: torch.nn.Module, batch: dict[str, Any]) -> tuple[torch.Tensor, dict[str, float]]:
    from perception import losses

    if config.task == "detector":
        return losses.detector_loss(net(batch["image"]), batch["boxes"], net.config.anchor)
    if config.task == "rope":
        return losses.rope_maps_loss(net(batch["image"]), batch, crossing_weight=config.crossing_weight)
    out = net(batch["image"])
    l_grad = losses.weighted_mse(out["gradient"], batch["gradient"], batch["rope"], config.rope_weight)
    overlap = losses.soft_margin if config.ropes == 1 else losses.sigmoid_mse
    l_over = overlap(out["overlap"], batch["overlap"], config.overlap_pos_weight)
    l_ends = losses.focal_loss(out["ends"], batch["ends"])
    loss = config.w_gradient * l_grad + config.w_overlap * l_over + config.w_ends * l_ends
    return loss, {"gradient": l_grad.item(), "overlap": l_over.item(), "ends": l_ends.item()}


def _val_ids(config: TrainConfig, val: Any) -> list:
    n = len(val.ids)
    picks = np.unique(np.linspace(0, n - 1, min(config.val_samples, n)).round().astype(int))
    return [val.ids[i] for i in picks]  # spread over every validation folder


def _validate(
    config: TrainConfig, net: torch.nn.Module, val: Any | None, conf: float = 0.3, decoder: dict | None = None
) -> dict[str, float]:
    from perception.training.evaluate import evaluate_detector, evaluate_gradient, evaluate_rope

    if val is None or config.val_samples == 0:
        return {}
    ids = _val_ids(config, val)
    if config.task == "rope":
        return {k: round(v, 5) for k, v in evaluate_rope(net, val, ids, decoder).items()}
    if config.task == "detector":
        return {k: round(v, 5) for k, v in evaluate_detector(net, val, ids, conf_threshold=conf).items()}
    return {k: round(v, 5) for k, v in evaluate_gradient(net, val, ids).items()}


def _save_checkpoint(path: Path, state: dict[str, Any]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    torch.save(state, tmp)
    tmp.replace(path)


_RESUME_KEYS = ("task", "ropes", "data", "batch", "lr", "seed", "base_width", "depth", "augment", "rope_weight",
                "w_gradient", "w_overlap", "w_ends", "overlap_pos_weight", "crop", "clip_grad", "init",
                "lr_decay", "crossing_weight")  # fmt: skip


def train(config: TrainConfig) -> Path:
    """Train one model as ``config`` says and write its weights and JSON config; return the weights path."""
    from tqdm import tqdm

    from perception.models import save_weights
    from perception.training.data import DetectorSamples, GradientSamples, RopeSamples, collate_detector, open_source

    config.check()
    torch.set_num_threads(config.threads)
    torch.manual_seed(config.seed)
    np.random.seed(config.seed)
    name = weights_name(config)
    out = Path(config.out)
    ckpt = Path(config.checkpoint_dir) if config.checkpoint_dir else out / "checkpoints" / name
    ckpt_file = ckpt / "last.pt"

    source = ConcatSource([open_source(d) for d in config.data])
    val = ConcatSource([open_source(d) for d in config.val_data]) if config.val_data else None
    if config.task == "rope":
        ds = RopeSamples(source, augment=config.augment, seed=config.seed, crop=config.crop)
    else:
        Samples = GradientSamples if config.task == "gradient" else DetectorSamples
        ds = Samples(source, augment=config.augment, seed=config.seed)
    net = _build_net(config)
    if config.init is not None:
        _load_init(net, config)
    opt = torch.optim.Adam(net.parameters(), lr=config.lr)
    step, history, used_seconds, running = 0, [], 0.0, {}
    if config.resume and ckpt_file.exists():
        state = torch.load(ckpt_file, map_location="cpu", weights_only=False)
        old = state["config"]
        now, defaults = asdict(config), {f.name: f.default for f in fields(TrainConfig)}
        diff = [k for k in _RESUME_KEYS if old.get(k, defaults.get(k)) != now.get(k)]  # a key added later: default
        if diff:
            raise PerceptionError(f"cannot resume from {ckpt_file}: it was trained with other {', '.join(diff)}")
        net.load_state_dict(state["model"])
        opt.load_state_dict(state["optimizer"])
        step, history, used_seconds = state["step"], state["history"], state.get("seconds", 0.0)
        running = state.get("running", {})
        torch.set_rng_state(state["torch_rng"])
        np.random.set_state(state["numpy_rng"])
    n = len(ds)
    per_epoch = n // config.batch
    val_every = config.val_every or per_epoch
    net.train()

    def checkpoint() -> None:
        _save_checkpoint(ckpt_file, {
            "model": net.state_dict(), "optimizer": opt.state_dict(), "step": step, "history": history,
            "torch_rng": torch.get_rng_state(), "numpy_rng": np.random.get_state(),
            "config": asdict(config), "seconds": used_seconds + time.monotonic() - t0, "running": running,
        })  # fmt: skip

    t0 = time.monotonic()
    stopped_early = False
    bar = tqdm(total=config.steps, initial=step, desc=name, disable=not config.progress, mininterval=10)
    while step < config.steps:
        epoch, idx = batch_indices(step, n, config.batch, config.seed)
        ds.set_epoch(epoch)
        items = [ds[int(i)] for i in idx]
        if config.task == "detector":
            batch = collate_detector(items)
        else:
            batch = {k: torch.stack([it[k] for it in items]) for k in items[0]}
        if config.lr_decay == "cosine":
            for group in opt.param_groups:
                group["lr"] = cosine_lr(config.lr, step, config.steps)
        loss, parts = _loss(config, net, batch)
        opt.zero_grad(set_to_none=True)
        loss.backward()
        if config.clip_grad:
            torch.nn.utils.clip_grad_norm_(net.parameters(), config.clip_grad)
        opt.step()
        step += 1
        bar.update(1)
        for k, v in {"loss": loss.item(), **parts}.items():
            running[k] = 0.9 * running.get(k, v) + 0.1 * v
        if step % config.log_every == 0:
            bar.set_postfix({k: f"{v:.4f}" for k, v in running.items()})
            print(f"{name} step {step}: " + ", ".join(f"{k} {v:.4f}" for k, v in running.items()), flush=True)
        if step % val_every == 0 and step < config.steps:
            metrics = _validate(config, net, val)
            if metrics:
                history.append({"step": step, "epoch": epoch, **metrics})
                print(f"{name} validation at step {step}: {metrics}", flush=True)
        over_budget = config.max_minutes is not None and time.monotonic() - t0 >= 60 * config.max_minutes
        if step % config.checkpoint_every == 0 or step == config.steps or over_budget:
            checkpoint()
        if over_budget and step < config.steps:
            stopped_early = True
            print(f"{name}: wall-clock budget of {config.max_minutes} min reached at step {step}", flush=True)
            break
    bar.close()
    seconds = used_seconds + time.monotonic() - t0

    weights = out / f"{name}.pt"
    record = {
        "kind": config.task,
        "ropes": config.ropes if config.task == "gradient" else None,
        "outputs": list(net.OUTPUTS) if hasattr(net, "OUTPUTS") else None,
        "input": {"width": 640, "height": 320, "pixels": "RGB, float in [0, 1] (uint8 / 255)"},
        "training": {
            **{
                k: v
                for k, v in asdict(config).items()
                if k not in ("data", "val_data", "out", "checkpoint_dir", "resume", "progress")
            },
            "steps_done": step,
            "stopped_early": stopped_early,
            "minutes": round(seconds / 60, 2),
            "optimizer": "Adam",
            "train_samples": n,
        },  # fmt: skip
        "data": {"train": list(config.data), "val": list(config.val_data)},
        "history": history,
    }
    save_weights(net, weights, {**record, "metrics": {}})
    # metrics of the weights as shipped (float16, reloaded)
    from perception.models import load_model

    shipped = load_model(weights)
    conf = 0.3
    if config.task == "detector" and val is not None and config.val_samples:
        from perception.training.evaluate import tune_threshold

        conf, f1 = tune_threshold(shipped.net, val, _val_ids(config, val))
        record["conf_threshold"] = conf
        record["f1_by_threshold"] = {str(t): round(v, 4) for t, v in f1.items()}
    if config.task == "rope" and val is not None and config.val_samples:
        from perception.training.evaluate import tune_tracer

        record["decoder"], record["decoder_by_setting"] = tune_tracer(shipped.net, val, _val_ids(config, val))
    record["metrics"] = _validate(config, shipped.net, val, conf, record.get("decoder"))
    save_weights(shipped.net, weights, record)
    print(f"{name}: wrote {weights} after {step} steps in {seconds / 60:.1f} min; metrics {record['metrics']}")
    return weights


def read_record(weights: str | Path) -> dict[str, Any]:
    """The JSON config written beside ``weights``."""
    return json.loads(Path(weights).with_suffix(".json").read_text())
