"""The knotcore command line: subcommands, JSON keys, exit status 2 with a one-line error."""

import json
import subprocess
import sys

import pytest

from knotcore.cli import main
from knotcore.examples import trefoil_curve


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_parse_json(capsys):
    code, out, err = run(capsys, "parse", "O1 U2 O3 U1 O2 U3", "--closed", "--json")
    assert code == 0 and err == ""
    obj = json.loads(out)
    assert obj["code"] == "(O1 U2 O3 U1 O2 U3)"
    assert obj["knotinfo"] == "[1, -2, 3, -1, 2, -3]"
    assert obj["crossings"] == [1, 2, 3] and obj["strands"] == 1 and obj["signed"] is False


def test_parse_to_one_notation(capsys):
    code, out, _ = run(capsys, "parse", "[1, -2, 3, -1, 2, -3]", "--to", "gauss")
    assert code == 0 and out.strip() == "O1 U2 O3 U1 O2 U3"


def test_invalid_code_exits_2_with_one_line(capsys):
    code, out, err = run(capsys, "parse", "O1 U2 O1")
    assert code == 2 and out == ""
    assert err.startswith("error: ") and err.count("\n") == 1
    assert "crossing 1" in err


def test_validate_not_realizable(capsys):
    code, out, err = run(capsys, "validate", "O1 O2 U1 U2", "--closed")
    assert code == 2 and "cannot be drawn in the plane" in err
    code, out, err = run(capsys, "validate", "O1 O2 U1 U2", "--json")
    assert code == 0 and json.loads(out)["realizable"] is True


def test_validate_json_on_failure(capsys):
    code, out, err = run(capsys, "validate", "O1 O2 U1 U2", "--closed", "--json")
    assert code == 2
    obj = json.loads(out)
    assert obj["valid"] is True and obj["realizable"] is False and "plane" in obj["error"]


def test_moves_json(capsys):
    code, out, _ = run(capsys, "moves", "U1- O1- O2+ U3+ O4+ U5- U6+ U2+ O3+ U4+ O6+ O5-", "--json")
    assert code == 0
    moves = json.loads(out)
    kinds = sorted((m["kind"], tuple(m["crossings"])) for m in moves)
    assert kinds == [("END", (1,)), ("END", (5,)), ("R1", (1,)), ("R2", (5, 6))]
    r2 = next(m for m in moves if m["kind"] == "R2")
    assert r2["rule"] == "face" and r2["grasp"]["which"] in ("first", "second")
    assert r2["result"] == "U1- O1- O2+ U3+ O4+ U2+ O3+ U4+"


def test_moves_unsigned_use_sequence_rules(capsys):
    code, out, _ = run(capsys, "moves", "O1 U1 O2 U3 O4 U2 O3 U4", "--json")
    assert code == 0 and {m["rule"] for m in json.loads(out)} == {"sequence"}
    code, out, _ = run(capsys, "moves", "O1 U1 O2 U3 O4 U2 O3 U4", "--realize", "--json")
    assert {m["rule"] for m in json.loads(out)} == {"face"}


def test_apply(capsys):
    code, out, _ = run(capsys, "apply", "O1+ U1+ O2+ U3+ O4+ U2+ O3+ U4+", "--kind", "R1")
    assert code == 0 and out.strip() == "O2+ U3+ O4+ U2+ O3+ U4+"
    code, out, err = run(capsys, "apply", "O1+ U1+", "--kind", "R2")
    assert code == 2 and "no move matches" in err
    code, out, err = run(capsys, "apply", "O1+ U1+", "--index", "7")
    assert code == 2 and "out of range" in err


def test_invariants_json(capsys):
    code, out, _ = run(capsys, "invariants", "O1+ U2+ O3+ U1+ O2+ U3+", "--closed", "--json")
    assert code == 0
    inv = json.loads(out)
    assert inv["crossings"] == 3 and inv["writhe"] == 3 and inv["linking"] == []
    assert inv["alexander"] == [1, -1, 1]
    assert inv["jones"] == {"min_power": 1, "coefficients": [1, 0, 1, -1]}
    code, out, _ = run(capsys, "invariants", "O1 U2 | U1 O2", "--closed", "--json")
    assert abs(json.loads(out)["linking"][0]["value"]) == 1


def test_from_curve(capsys, tmp_path):
    f = tmp_path / "rope.json"
    f.write_text(json.dumps({"strands": [trefoil_curve()]}))
    svg = tmp_path / "rope.svg"
    code, out, _ = run(capsys, "from-curve", str(f), "--json", "-o", str(svg))
    assert code == 0
    obj = json.loads(out)
    assert obj["code"] == "O1- U2- O3- U1- O2- U3-"
    c = obj["crossings"][0]
    assert set(c) >= {"label", "position", "sign", "over", "under"}
    assert set(c["over"]) == {"strand", "segment", "arc_length", "z", "tangent"}
    assert svg.read_text().startswith("<svg") or "<svg" in svg.read_text()[:200]


def test_from_curve_bad_input(capsys, tmp_path):
    f = tmp_path / "bad.json"
    f.write_text("{not json")
    code, _, err = run(capsys, "from-curve", str(f))
    assert code == 2 and "is not JSON" in err
    f.write_text(json.dumps({"strands": [[[0, 0, 0]]]}))
    code, _, err = run(capsys, "from-curve", str(f))
    assert code == 2 and err.startswith("error: strand 1")
    code, _, err = run(capsys, "from-curve", str(tmp_path / "missing.json"))
    assert code == 2 and "cannot read" in err


def test_draw(capsys, tmp_path):
    out = tmp_path / "t.svg"
    code, text, _ = run(capsys, "draw", "O1 U2 O3 U1 O2 U3", "--closed", "-o", str(out))
    assert code == 0 and out.exists() and "<svg" in out.read_text()


def test_code_from_file_and_stdin(capsys, tmp_path, monkeypatch):
    f = tmp_path / "code.txt"
    f.write_text("O1 U1\n")
    code, out, _ = run(capsys, "parse", f"@{f}", "--to", "knotinfo")
    assert code == 0 and out.strip() == "[1, -1]"
    code, _, err = run(capsys, "parse", "@/nonexistent/file")
    assert code == 2 and "cannot read" in err


@pytest.mark.parametrize("argv", [["parse", "O1 U2 O1"], ["validate", "O1 O2 U1 U2", "--closed"]])
def test_module_entry_point_exits_2_without_traceback(argv):
    r = subprocess.run([sys.executable, "-m", "knotcore", *argv], capture_output=True, text=True)
    assert r.returncode == 2
    assert "Traceback" not in r.stderr and r.stderr.startswith("error: ")


def test_demo_writes_pictures_and_report(tmp_path, capsys):
    code, out, _ = run(capsys, "demo", "--out", str(tmp_path / "demo"))
    assert code == 0
    report = json.loads((tmp_path / "demo" / "report.json").read_text())
    assert report["final_code"] == "-"
    assert [s["move"]["kind"] for s in report["steps"]][:2] == ["R2", "R1"]
    assert all(s["closures_kept"] for s in report["steps"] if s["move"]["kind"] != "END")
    assert len(list((tmp_path / "demo").glob("*.svg"))) == len(report["pictures"]) >= 3
