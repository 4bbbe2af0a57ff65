"""Loading the shipped models: protocols, round trips, and WeightsError on bad files and configs."""

import json
import shutil

import numpy as np
import pytest
import torch

from perception.errors import ImageError, WeightsError
from perception.models import (
    DetectorModel,
    GradientModel,
    load_detector,
    load_gradient_model,
    load_model,
    load_rope_model,
    save_weights,
)
from perception.nets import CrossingDetector, GradientNet, RopeNet
from perception.protocols import Box, GradientMapper, GradientOutput, RopeMapper
from perception.protocols import CrossingDetector as DetectorProtocol


@pytest.fixture()
def gradient_weights(tmp_path):
    torch.manual_seed(0)
    return save_weights(GradientNet(base_width=4, depth=3), tmp_path / "g.pt", {"kind": "gradient", "ropes": 2})


@pytest.fixture()
def detector_weights(tmp_path):
    torch.manual_seed(0)
    net = CrossingDetector(base_width=4)
    with torch.no_grad():
        net.head.bias[0] = 10.0  # every cell confident: decoding and NMS have work to do
    return save_weights(net, tmp_path / "d.pt", {"kind": "detector", "ropes": None})


def test_gradient_model_round_trip_and_protocol(gradient_weights):
    model = load_gradient_model(2, gradient_weights)
    assert isinstance(model, GradientModel) and isinstance(model, GradientMapper)
    assert model.config["weights_dtype"] == "float16" and model.ropes == 2
    image = np.random.default_rng(0).integers(0, 255, size=(40, 70, 3), dtype=np.uint8)  # padded inside
    out = model(image)
    assert isinstance(out, GradientOutput)
    assert out.gradient.shape == (40, 70, 3) and out.overlap.shape == out.ends.shape == (40, 70)
    assert 0.0 <= out.overlap.min() <= out.overlap.max() <= 1.0
    state = torch.load(gradient_weights, weights_only=True)
    assert all(v.dtype == torch.float16 for v in state.values() if v.is_floating_point())


def test_detector_model_gives_boxes_inside_the_image(detector_weights):
    model = load_detector(detector_weights)
    assert isinstance(model, DetectorModel) and isinstance(model, DetectorProtocol)
    image = np.zeros((64, 128, 3), np.uint8)
    boxes = model(image)
    assert boxes and all(isinstance(b, Box) for b in boxes)
    arr = model.boxes(image)
    assert arr.shape[1] == 5 and (arr[:, 2] <= 128).all() and (arr[:, 0] >= 0).all()
    assert (np.diff(arr[:, 4]) <= 1e-6).all()  # best first
    assert isinstance(load_model(detector_weights), DetectorModel)


def test_missing_and_truncated_weights(gradient_weights, tmp_path):
    with pytest.raises(WeightsError, match="no config"):
        load_gradient_model(1, tmp_path / "absent.pt")
    shutil.copy(gradient_weights.with_suffix(".json"), tmp_path / "absent.json")
    with pytest.raises(WeightsError, match="no weights file"):
        load_gradient_model(2, tmp_path / "absent.pt")
    data = gradient_weights.read_bytes()
    gradient_weights.write_bytes(data[: len(data) // 2])
    with pytest.raises(WeightsError, match="not a readable weights file"):
        load_gradient_model(2, gradient_weights)


def test_mismatched_configs(gradient_weights, detector_weights):
    with pytest.raises(WeightsError, match="trained for 2 rope"):
        load_gradient_model(1, gradient_weights)
    with pytest.raises(WeightsError, match="not a detector"):
        load_detector(gradient_weights)
    with pytest.raises(WeightsError, match="1 or 2 ropes"):
        load_gradient_model(3, gradient_weights)
    with pytest.raises(WeightsError, match="not a rope-maps model"):
        load_rope_model(gradient_weights)
    cfg_path = gradient_weights.with_suffix(".json")
    cfg = json.loads(cfg_path.read_text())
    cfg["architecture"]["base_width"] = 8  # another network than the weights
    cfg_path.write_text(json.dumps(cfg))
    with pytest.raises(WeightsError, match="does not match its config"):
        load_gradient_model(2, gradient_weights)
    cfg["architecture"] = {"base_width": 4, "colour": "red"}
    cfg_path.write_text(json.dumps(cfg))
    with pytest.raises(WeightsError, match="does not fit GradientNet"):
        load_gradient_model(2, gradient_weights)
    cfg_path.write_text("{not json")
    with pytest.raises(WeightsError, match="not a readable JSON"):
        load_gradient_model(2, gradient_weights)


def test_bad_images_are_refused(gradient_weights):
    model = load_gradient_model(2, gradient_weights)
    with pytest.raises(ImageError, match="uint8 RGB"):
        model(np.zeros((32, 64), np.uint8))
    with pytest.raises(ImageError, match="uint8 RGB"):
        model(np.zeros((32, 64, 3), np.float32))


def test_rope_model_round_trip_and_protocol(tmp_path):
    from perception.rope_maps import RopeMaps

    torch.manual_seed(0)
    weights = save_weights(RopeNet(base_width=4, depth=3), tmp_path / "r.pt", {"kind": "rope"})
    model = load_rope_model(weights)
    assert isinstance(model, RopeMapper) and isinstance(load_model(weights), type(model))
    maps = model(np.zeros((40, 70, 3), np.uint8))  # padded to the net's multiple, cropped back
    assert isinstance(maps, RopeMaps) and maps.shape == (40, 70)
    with pytest.raises(WeightsError, match="not a detector"):
        load_detector(weights)


def test_shipped_weights_load():
    image = np.zeros((320, 640, 3), np.uint8)
    assert load_rope_model()(image).shape == (320, 640)
    for ropes in (1, 2):
        out = load_gradient_model(ropes)(image)
        assert out.gradient.shape == (320, 640, 3)
    assert isinstance(load_detector()(image), list)
