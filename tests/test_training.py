"""Training: data sets and augmentation, a few steps of both tasks, resume == uninterrupted, evaluation."""

from pathlib import Path

import numpy as np
import pytest
import torch

from perception.errors import PerceptionError
from perception.training.data import (
    DetectorSamples,
    FolderSource,
    GradientSamples,
    RopeSamples,
    flip_direction,
    photometric,
)
from perception.training.evaluate import evaluate, match_boxes
from perception.training.train import TrainConfig, batch_indices, train

H, W = 32, 64


def write_fake_folder(root: Path, count: int, seed: int = 0) -> Path:
    """A tiny data folder in the layout of perception.synth: one horizontal rope, one crossing box."""
    import cv2

    rng = np.random.default_rng(seed)
    for sub in ("images", "gradient", "overlap", "masks", "ends", "labels"):
        (root / sub).mkdir(parents=True, exist_ok=True)
    for i in range(count):
        sid = f"{i:06d}"
        y = int(rng.integers(8, 24))
        image = rng.integers(0, 80, size=(H, W, 3), dtype=np.uint8)
        image[y - 2 : y + 2] = 230
        gradient = np.zeros((H, W, 3), np.uint8)
        gradient[..., 0] = 255
        gradient[y - 2 : y + 2, :, 0] = 0
        gradient[y - 2 : y + 2, :, 1] = np.linspace(255, 0, W).astype(np.uint8)
        gradient[y - 2 : y + 2, :, 2] = np.linspace(0, 255, W).astype(np.uint8)
        mask = np.zeros((H, W), np.uint8)
        mask[y - 2 : y + 2] = 1
        overlap = np.zeros((H, W), np.uint8)
        overlap[y - 2 : y + 2, 30:34] = 255
        ends = np.zeros((H, W), np.uint8)
        ends[y - 2 : y + 2, 2:6] = 255
        for sub, a in (("images", image), ("gradient", gradient)):
            cv2.imwrite(str(root / sub / f"{sid}.png"), cv2.cvtColor(a, cv2.COLOR_RGB2BGR))
        for sub, a in (("overlap", overlap), ("masks", mask), ("ends", ends)):
            cv2.imwrite(str(root / sub / f"{sid}.png"), a)
        (root / "labels" / f"{sid}.txt").write_text(f"0 {32 / W} {y / H} {16 / W} {16 / H}\n")
    return root


@pytest.fixture(scope="module")
def folder(tmp_path_factory) -> Path:
    return write_fake_folder(tmp_path_factory.mktemp("synth"), 6)


@pytest.fixture(scope="module")
def scene_folder(tmp_path_factory) -> Path:
    """The fake folder with a scene file per sample (its horizontal rope), as the rope task needs."""
    import json

    from perception.scene import Scene

    root = write_fake_folder(tmp_path_factory.mktemp("synth-scenes"), 6)
    ids = FolderSource(root).ids
    (root / "scenes").mkdir()
    for sid in ids:
        mask = cv2_read(root / "masks" / f"{sid}.png")
        y = float(np.flatnonzero(mask.any(axis=1)).mean())
        scene = Scene.from_polylines([np.array([[-2.0, y, 0.0], [W + 2.0, y, 0.0]])], widths=[4.0], image_size=(W, H))
        (root / "scenes" / f"{sid}.json").write_text(json.dumps(scene.to_json()))
    return root


def cv2_read(path: Path) -> np.ndarray:
    import cv2

    return cv2.imread(str(path), cv2.IMREAD_GRAYSCALE)


def test_folder_source_reads_the_layout(folder):
    src = FolderSource(folder)
    assert src.ids == [f"{i:06d}" for i in range(6)]
    s = src.sample(src.ids[0])
    assert s.image.shape == (H, W, 3) and s.gradient[0, 0].tolist() == [255, 0, 0]
    assert s.boxes.shape == (1, 4) and np.allclose(s.boxes[0, [0, 2]], [24, 40])
    with pytest.raises(PerceptionError, match="no images"):
        FolderSource(folder / "labels")


def test_gradient_samples_flip_labels_with_the_image(folder):
    src = FolderSource(folder)
    plain = GradientSamples(src)[0]
    assert plain["image"].shape == (3, H, W) and plain["rope"].shape == (1, H, W)
    assert set(plain["overlap"].unique().tolist()) == {0.0, 1.0}
    ds = GradientSamples(src, augment=True, seed=3)
    flipped = [ds[i] for i in range(6)]
    again = [ds[i] for i in range(6)]
    assert all(torch.equal(a["image"], b["image"]) for a, b in zip(flipped, again))  # deterministic
    for item, i in zip(flipped, range(6)):
        base = GradientSamples(src)[i]
        assert torch.equal(item["rope"], base["rope"]) or torch.equal(item["rope"], base["rope"].flip(1))
        # the gradient map flips exactly when the rope mask does
        same = torch.equal(item["rope"], base["rope"])
        assert torch.equal(item["gradient"], base["gradient"] if same else base["gradient"].flip(1))
    ds.set_epoch(1)
    assert not torch.equal(ds[0]["image"], flipped[0]["image"])


def test_detector_samples_flip_boxes(folder):
    src = FolderSource(folder)
    ds = DetectorSamples(src, augment=True, seed=0)
    for i in range(6):
        b = ds[i]["boxes"]
        truth = torch.from_numpy(src.sample(src.ids[i]).boxes).float()
        widths = b[:, 2:] - b[:, :2]
        assert torch.allclose(widths, truth[:, 2:] - truth[:, :2])
        assert float(b.min()) >= 0 and float(b[:, 2].max()) <= W


def test_photometric_keeps_dtype_and_changes_pixels():
    image = np.full((4, 4, 3), 128, np.uint8)
    out = photometric(image, np.random.default_rng(0))
    assert out.dtype == np.uint8 and out.shape == image.shape and not np.array_equal(out, image)


def test_batch_indices_cover_each_epoch_once():
    seen = np.concatenate([batch_indices(s, 10, 3, seed=1)[1] for s in range(3)])
    assert sorted(seen.tolist()) == sorted(set(seen.tolist())) and len(seen) == 9
    assert batch_indices(3, 10, 3, seed=1)[0] == 1
    with pytest.raises(PerceptionError, match="larger than"):
        batch_indices(0, 2, 3, seed=1)


def _config(folder, out, **kw):
    base = dict(task="gradient", data=[str(folder)], val_data=[str(folder)], out=str(out), steps=4, batch=2,
                base_width=4, depth=2, checkpoint_every=2, val_samples=2, progress=False, log_every=2)  # fmt: skip
    return TrainConfig(**{**base, **kw})


def _state(weights: Path) -> dict:
    return torch.load(weights, weights_only=True)


def test_resume_gives_the_uninterrupted_result(folder, tmp_path):
    whole = train(_config(folder, tmp_path / "a"))
    part = _state(train(_config(folder, tmp_path / "b", steps=2)))
    assert part.keys() == _state(whole).keys()
    resumed = train(_config(folder, tmp_path / "b", resume=True))
    a, b = _state(whole), _state(resumed)
    assert all(torch.equal(a[k], b[k]) for k in a)
    assert not all(torch.equal(a[k], part[k]) for k in a)
    import json

    rec = json.loads(resumed.with_suffix(".json").read_text())
    assert rec["training"]["steps_done"] == 4 and rec["kind"] == "gradient" and rec["ropes"] == 1
    assert rec["architecture"] == {"base_width": 4, "depth": 2, "norm": "batch", "internal_scale": 2, "coords": True}
    assert set(rec["metrics"]) >= {"gradient_mae", "rope_iou", "overlap_iou"}
    with pytest.raises(PerceptionError, match="other lr"):
        train(_config(folder, tmp_path / "b", resume=True, lr=0.5, steps=6))


def test_max_minutes_stops_after_a_checkpoint(folder, tmp_path):
    weights = train(_config(folder, tmp_path, steps=50, max_minutes=1e-6, ropes=2))
    import json

    rec = json.loads(weights.with_suffix(".json").read_text())
    assert rec["training"]["stopped_early"] and rec["training"]["steps_done"] == 1
    ckpt = torch.load(tmp_path / "checkpoints" / "gradient-2rope" / "last.pt", weights_only=False)
    assert ckpt["step"] == 1


def test_detector_trains_and_evaluates(folder, tmp_path):
    weights = train(_config(folder, tmp_path, task="detector", steps=2, base_width=4))
    assert weights.name == "detector.pt"
    import json

    from perception.models import load_detector

    rec = json.loads(weights.with_suffix(".json").read_text())
    assert rec["conf_threshold"] in [float(t) for t in rec["f1_by_threshold"]]
    assert load_detector(weights).conf_threshold == rec["conf_threshold"]
    assert load_detector(weights, conf_threshold=0.9).conf_threshold == 0.9
    metrics = evaluate(weights, folder, limit=3)
    assert set(metrics) >= {"precision", "recall", "f1"} and metrics["images"] == 3
    assert 0.0 <= metrics["recall"] <= 1.0


def test_bad_config_is_refused(folder, tmp_path):
    with pytest.raises(PerceptionError, match="task"):
        train(_config(folder, tmp_path, task="yolo"))
    with pytest.raises(PerceptionError, match="not a data folder"):
        train(_config(folder, tmp_path, data=[str(tmp_path)]))


def test_match_boxes_is_one_to_one():
    truth = np.array([[0, 0, 10, 10]])
    pred = np.array([[0, 0, 10, 10], [0, 0, 10, 11], [50, 50, 60, 60]])
    assert match_boxes(pred, truth) == 1
    assert match_boxes(pred[:0], truth) == 0


def test_command_line(folder, tmp_path, capsys):
    from perception.training.cli import main

    assert main(["train", "--task", "gradient", "--data", str(tmp_path), "--out", str(tmp_path)]) == 2
    assert capsys.readouterr().err.startswith("error: ")
    with pytest.raises(SystemExit) as e:
        main(["train", "--task", "gradient", "--data", str(folder), "--out", str(tmp_path), "--steps", "0"])
    assert e.value.code == 2
    args = ["train", "--task", "detector", "--data", str(folder), "--out", str(tmp_path), "--steps", "1"]
    assert main([*args, "--batch", "2", "--width", "4", "--no-progress", "--val-samples", "0"]) == 0
    capsys.readouterr()
    assert main(["evaluate", str(tmp_path / "detector.pt"), "--data", str(folder), "--json", "--limit", "2"]) == 0
    import json

    assert json.loads(capsys.readouterr().out)["images"] == 2
    assert main(["evaluate", str(tmp_path / "none.pt"), "--data", str(folder)]) == 2


def test_folder_source_lists_complete_scenes_only(tmp_path):
    root = write_fake_folder(tmp_path, 3)
    (root / "scenes").mkdir()
    for sid in ("000000", "000002"):  # the scene file is the generator's commit marker
        (root / "scenes" / f"{sid}.json").write_text("{}")
    assert FolderSource(root).ids == ["000000", "000002"]


def test_rope_samples_turn_the_direction_map_with_the_image(scene_folder):
    src = FolderSource(scene_folder)
    plain = RopeSamples(src)[0]
    assert plain["direction"].shape == (2, H, W) and plain["rope"].shape == (1, H, W)
    on = plain["rope"][0] > 0
    assert torch.allclose(plain["direction"][:, on], torch.tensor([[1.0], [0.0]]))  # a horizontal rope
    ds = RopeSamples(src, augment=True, seed=5, crop=32)
    items = [ds[i] for i in range(6)]
    assert all(it["image"].shape == (3, 32, 32) for it in items)
    for it in items:  # square crops may be transposed: the rope is then vertical, cos 2φ = -1
        on = it["rope"][0] > 0
        c = it["direction"][0, on]
        assert torch.allclose(c, torch.ones_like(c)) or torch.allclose(c, -torch.ones_like(c))
        assert torch.allclose(it["direction"][1, on], torch.zeros_like(c))
    assert all(torch.equal(a["image"], b["image"]) for a, b in zip(items, [ds[i] for i in range(6)]))


def test_flip_direction_matches_a_flipped_rope():
    t = np.array([[3.0, 1.0]])
    from perception.rope_maps import doubled_angle

    d = doubled_angle(t)
    assert np.allclose(flip_direction(d, horizontal=True), doubled_angle(t * [-1, 1]))
    assert np.allclose(flip_direction(d, vertical=True), doubled_angle(t * [1, -1]))
    assert np.allclose(flip_direction(d, horizontal=True, vertical=True), d)
    assert np.allclose(flip_direction(d, transpose=True), doubled_angle(t[:, ::-1]))


def test_rope_task_trains_resumes_and_evaluates(scene_folder, tmp_path):
    import json

    from perception.models import load_rope_model
    from perception.rope_maps import RopeMaps

    cfg = dict(task="rope", crop=32, depth=2, base_width=4, clip_grad=1.0)
    whole = train(_config(scene_folder, tmp_path / "a", **cfg))
    assert whole.name == "rope.pt"
    train(_config(scene_folder, tmp_path / "b", steps=2, **cfg))
    resumed = train(_config(scene_folder, tmp_path / "b", resume=True, **cfg))
    a, b = _state(whole), _state(resumed)
    assert all(torch.equal(a[k], b[k]) for k in a)
    rec = json.loads(whole.with_suffix(".json").read_text())
    assert rec["kind"] == "rope" and rec["outputs"] == ["rope", "direction", "overlap", "ends"]
    assert set(rec["decoder"]) == {"threshold", "end_threshold", "close"} and len(rec["decoder_by_setting"]) == 24
    from perception.trace_pipeline import decoder_for
    from perception.training.evaluate import retune_tracer

    assert decoder_for(rec).threshold == rec["decoder"]["threshold"]
    assert retune_tracer(whole, [scene_folder], limit=2) in [{k: v for k, v in r.items() if k in rec["decoder"]}
                                                            for r in rec["decoder_by_setting"]]  # fmt: skip
    assert set(rec["metrics"]) == {"rope_iou", "direction_error", "overlap_iou", "ends_iou", "exact"}
    maps = load_rope_model(whole)(np.zeros((H, W, 3), np.uint8))
    assert isinstance(maps, RopeMaps) and maps.shape == (H, W)
    assert maps.rope.min() >= 0.0 and maps.rope.max() <= 1.0 and np.abs(maps.direction).max() <= 1.0
    metrics = evaluate(whole, scene_folder, limit=2)
    assert 0.0 <= metrics["exact"] <= 1.0 and metrics["direction_error"] >= 0.0


def test_a_fine_tune_starts_from_the_init_weights_and_decays_its_lr(scene_folder, tmp_path):
    import json

    from perception.training.train import cosine_lr

    cfg = dict(task="rope", crop=32, depth=2, base_width=4)
    first = train(_config(scene_folder, tmp_path / "a", **cfg))
    zero = train(_config(scene_folder, tmp_path / "b", init=str(first), lr=1e-12, steps=1, **cfg))
    a, b = _state(first), _state(zero)  # a vanishing lr: the fine-tune is its init, to float16
    learnt = [k for k in a if "running" not in k and "num_batches" not in k]  # batch-norm statistics still move
    assert learnt and all(torch.allclose(a[k].float(), b[k].float(), atol=1e-3) for k in learnt)
    fresh = train(_config(scene_folder, tmp_path / "g", lr=1e-12, steps=1, **cfg))
    assert not all(torch.allclose(a[k].float(), _state(fresh)[k].float(), atol=1e-3) for k in learnt)
    with pytest.raises(PerceptionError, match="architecture"):
        train(_config(scene_folder, tmp_path / "c", init=str(first), **{**cfg, "base_width": 8}))
    with pytest.raises(PerceptionError, match="no weights file"):
        train(_config(scene_folder, tmp_path / "d", init=str(tmp_path / "none.pt"), **cfg))
    with pytest.raises(PerceptionError, match="lr_decay"):
        train(_config(scene_folder, tmp_path / "e", lr_decay="step", **cfg))
    assert cosine_lr(1e-3, 0, 100) == pytest.approx(1e-3) and cosine_lr(1e-3, 100, 100) == pytest.approx(5e-5)
    assert cosine_lr(1e-3, 25, 100) > cosine_lr(1e-3, 50, 100) > cosine_lr(1e-3, 75, 100)
    decayed = train(_config(scene_folder, tmp_path / "f", lr_decay="cosine", **cfg))
    assert json.loads(decayed.with_suffix(".json").read_text())["training"]["lr_decay"] == "cosine"


def test_the_crossing_weight_changes_the_rope_task_and_is_recorded(scene_folder, tmp_path):
    import json

    cfg = dict(task="rope", crop=32, depth=2, base_width=4, steps=2)
    plain = train(_config(scene_folder, tmp_path / "a", **cfg))
    heavy = train(_config(scene_folder, tmp_path / "b", crossing_weight=40.0, **cfg))
    assert json.loads(heavy.with_suffix(".json").read_text())["training"]["crossing_weight"] == 40.0
    a, b = _state(plain), _state(heavy)
    assert not all(torch.equal(a[k], b[k]) for k in a)  # the same seed and data: only the loss differs
    with pytest.raises(PerceptionError, match="crossing_weight"):  # part of what a resume must match
        train(_config(scene_folder, tmp_path / "b", resume=True, **cfg))


def test_tune_tracer_told_passes_each_images_rope_count(scene_folder, monkeypatch):
    """Told, every decode gets the scene's rope count (as the robot's decoder does); untold, none."""
    from perception.nets import RopeNet
    from perception.tracer import TraceDecoder
    from perception.training.data import open_source
    from perception.training.evaluate import tune_tracer

    seen: list[object] = []
    real = TraceDecoder.__call__

    def spy(self, maps, *, ropes=None):
        seen.append(ropes)
        return real(self, maps, ropes=ropes)

    monkeypatch.setattr(TraceDecoder, "__call__", spy)
    src, grid = open_source(scene_folder), {"threshold": (0.5,), "close": (0, 3)}
    net = RopeNet(base_width=4, depth=2)
    best, table = tune_tracer(net, src, src.ids[:2], grid, told=True)
    assert (
        seen == [1] * 4
        and all(r["told"] and r["images"] == 2 for r in table)
        and best in [{k: r[k] for k in grid} for r in table]
    )
    seen.clear()
    _, table = tune_tracer(net, src, src.ids[:2], grid)
    assert seen == [None] * 4 and not any("told" in r for r in table)
