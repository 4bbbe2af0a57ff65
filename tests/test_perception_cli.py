"""``python -m perception recognize``: output, JSON, the annotated picture and errors (oracle-backed)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest
from paint import loop_rope, paint, two_ropes

from perception.cli import build_parser, main


def _write(root: Path, sample_id: str, p) -> Path:
    for folder in ("images", "gradient", "ends", "scenes"):
        (root / folder).mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(root / "images" / f"{sample_id}.png"), cv2.cvtColor(p.image, cv2.COLOR_RGB2BGR))
    cv2.imwrite(str(root / "gradient" / f"{sample_id}.png"), cv2.cvtColor(p.gradient, cv2.COLOR_RGB2BGR))
    cv2.imwrite(str(root / "ends" / f"{sample_id}.png"), p.ends)
    (root / "scenes" / f"{sample_id}.json").write_text(json.dumps(p.scene.to_json()))
    return root / "images" / f"{sample_id}.png"


@pytest.fixture(scope="module")
def data(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("synth")
    _write(root, "loop", paint([loop_rope()]))
    _write(root, "two", paint(two_ropes()))
    return root


@pytest.mark.parametrize("method", ["trace", "seed"])
def test_recognize_text(data, capsys, method):
    assert main(["recognize", str(data / "images" / "loop.png"), "--oracle", str(data), "--method", method]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("scene type: one-rope (seed rule: one-rope; extended rule: one-rope, 2 end(s) seen)")
    assert out[1] == "gauss: U1- O1-"
    assert out[2] == "seed:  1(0); 1 1"


@pytest.mark.parametrize(("method", "source"), [("trace", "tracer"), ("seed", "seed-decoder")])
def test_recognize_json_and_picture(data, tmp_path, capsys, method, source):
    pic = tmp_path / "annotated.png"
    args = ["recognize", str(data / "images" / "two.png"), "--oracle", str(data), "--json", "-o", str(pic)]
    code = main([*args, "--method", method])
    assert code == 0
    obj = json.loads(capsys.readouterr().out)
    assert {"code", "seed", "ropes", "crossings", "scene_type", "warnings"} <= set(obj)
    assert obj["ropes"] == 2 and obj["crossings"] == 2 and obj["scene_type"] == "two-rope"
    assert obj["seed"].startswith("1(X") and "L2:" in obj["seed"]
    assert obj["scene"]["source"] == source
    img = cv2.imread(str(pic))
    assert img is not None and img.shape[0] >= 320 and img.shape[1] == 2 * 640 + 4


def test_bad_input_exits_2_with_one_line(tmp_path, capsys):
    assert main(["recognize", str(tmp_path / "missing.png")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: no such image file") and err.count("\n") == 1
    big = tmp_path / "big.png"
    cv2.imwrite(str(big), np.zeros((720, 1280, 3), np.uint8))
    assert main(["recognize", str(big)]) == 2
    assert "the models take 640x320" in capsys.readouterr().err
    with pytest.raises(SystemExit) as e:
        main(["recognize"])
    assert e.value.code == 2 and capsys.readouterr().err.startswith("error: ")


def test_oracle_without_ground_truth(data, tmp_path, capsys):
    other = tmp_path / "other.png"
    cv2.imwrite(str(other), np.zeros((320, 640, 3), np.uint8))
    assert main(["recognize", str(other), "--oracle", str(data)]) == 2
    assert "no scenes/other.json" in capsys.readouterr().err


def test_empty_table_is_no_diagram(tmp_path, capsys):
    root = tmp_path / "d"
    p = paint([loop_rope()])
    path = _write(root, "empty", p)
    g = np.zeros_like(p.gradient)
    g[..., 0] = 255
    cv2.imwrite(str(root / "gradient" / "empty.png"), cv2.cvtColor(g, cv2.COLOR_RGB2BGR))
    assert main(["recognize", str(path), "--oracle", str(root), "--json"]) == 1
    obj = json.loads(capsys.readouterr().out)
    assert obj["code"] is None and any("empty" in w for w in obj["warnings"])


def test_subcommands_registered():
    parser, missing = build_parser()
    names = set(parser._subparsers._group_actions[0].choices)  # noqa: SLF001 - argparse keeps them there
    assert "recognize" in names
    for module_names in ("synth", "train"):
        assert module_names in names or any(m.startswith(module_names) for m in missing)


def test_module_entry_point():
    run = subprocess.run([sys.executable, "-m", "perception", "--help"], capture_output=True, text=True, timeout=60)
    assert run.returncode == 0 and "recognize" in run.stdout


@pytest.mark.parametrize("method", ["trace", "seed"])
def test_recognize_told_the_rope_count(data, capsys, method):
    args = ["recognize", str(data / "images" / "loop.png"), "--oracle", str(data), "--method", method]
    assert main([*args, "--ropes", "1"]) == 0
    assert "gauss: U1- O1-" in capsys.readouterr().out
