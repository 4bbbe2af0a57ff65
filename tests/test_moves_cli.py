"""``python -m moves plan``: text and JSON output, and one-line errors with exit status 2."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from moves.cli import main

TANGLE = "U1- O1- O2+ U3+ O4+ U5- U6+ U2+ O3+ U4+ O6+ O5-"
TWO_ROPES = "... O1+ U2+ O3+ ... | ... U1+ O2+ U3+ U4+ O4+ ..."


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_plan_text(capsys):
    code, out, err = run(capsys, "plan", TANGLE, "--strategy", "paper")
    assert code == 0 and err == ""
    lines = out.splitlines()
    assert lines[0] == "strategy: paper"
    assert "  1. R2 on crossings 5,6: grasp rope 1 segment 11 (second)" in lines
    assert "       -> U1- O1- O2+ U3+ O4+ U2+ O3+ U4+" in lines
    assert any("turn clockwise" in line for line in lines)
    assert lines[-1].startswith("result:   0 crossings in 5 moves")


def test_plan_json_keys(capsys):
    code, out, _ = run(capsys, "plan", TANGLE, "--json")
    obj = json.loads(out)
    assert code == 0
    for key in ("strategy", "steps", "reached_zero", "reason", "final_code", "cost"):
        assert key in obj
    assert obj["strategy"] == "optimal" and obj["reached_zero"] and obj["final_code"] == "-" and obj["cost"] == 5
    for step in obj["steps"]:
        assert {"kind", "crossings", "strands", "grasp", "turn", "result"} <= set(step)
    assert obj["steps"][0]["kind"] == "R2" and obj["steps"][0]["grasp"]["which"] == "second"


def test_plan_unreachable(capsys):
    code, out, _ = run(capsys, "plan", TWO_ROPES, "--json", "--strategy", "wakamatsu")
    obj = json.loads(out)
    assert code == 0 and not obj["reached_zero"]
    assert obj["reason"].startswith("ropes 1 and 2 have linking number 3/2 and no free end")
    assert obj["final_code"] == "... O1+ U2+ O3+ ... | ... U1+ O2+ U3+ ..."
    code, out, _ = run(capsys, "plan", TWO_ROPES)
    assert "0 crossings not reached: ropes 1 and 2 have linking number 3/2" in out and "simplest:" in out


def test_plan_closed_unsigned_and_costs(capsys):
    code, out, _ = run(capsys, "plan", "O1 U1", "--closed", "--json", "--costs", "r1=2")
    obj = json.loads(out)
    assert code == 0 and obj["realized"] and obj["cost"] == 2 and obj["start_code"].startswith("(")
    assert any("realization" in n for n in obj["notes"])


@pytest.mark.parametrize(
    "argv, message",
    [
        (["plan", "O1 O1"], "error: crossing 1 is over twice"),
        (["plan", "O1 O2 U1 U2", "--closed"], "error: the code cannot be drawn in the plane"),
        (["plan", TANGLE, "--strategy", "fast"], "error: argument --strategy: invalid choice"),
        (["plan", TANGLE, "--costs", "end=-1"], "error: the cost of end must be a positive finite number"),
        (["plan", TANGLE, "--strategy", "paper", "--max-nodes", "5"], "error: --max-moves and --max-nodes only"),
        (["plan", TANGLE, "--max-nodes", "0"], "error: argument --max-nodes: expected a positive integer"),
        (["plan", "@/nonexistent/file"], "error: cannot read /nonexistent/file"),
        ([], "error: the following arguments are required"),
    ],
)
def test_bad_input_exits_2_with_one_line(capsys, argv, message):
    code, out, err = run(capsys, *argv)
    assert code == 2 and out == ""
    assert err.startswith(message) and err.count("\n") == 1


def test_python_dash_m_moves():
    root = Path(__file__).resolve().parents[1]
    env = dict(os.environ, PYTHONPATH=str(root))
    ok = subprocess.run(
        [sys.executable, "-m", "moves", "plan", "O1+ U1+", "--json"], capture_output=True, text=True, env=env, cwd=root
    )
    assert ok.returncode == 0 and json.loads(ok.stdout)["reached_zero"]
    bad = subprocess.run(
        [sys.executable, "-m", "moves", "plan", "Q"], capture_output=True, text=True, env=env, cwd=root
    )
    assert bad.returncode == 2 and bad.stderr.startswith("error: ") and "Traceback" not in bad.stderr
