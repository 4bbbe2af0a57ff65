"""Benchmark: the perception pipeline on held-out synthetic scenes (unseen cloths and objects).

Run: ``.venv/bin/python bench/bench_perception.py`` (``--quick`` for 20 + 20 scenes, ``--help`` for the
options). The test sets are written by :func:`perception.synth.write_dataset` with ``split="test"``
(background families plaid, floral, noise and objects can, mug, book, none of which training sees) and
crossings 0-8: ``data/bench-test-1`` (one rope, seed 9001) and ``data/bench-test-2`` (two ropes, 2/3
``two-out`` and 1/3 ``two-in``, seed 9002). The training sets used seeds 1 and 2 and the validation sets
101 and 102. Writing resumes, so a second run reuses the scenes.

Configurations, each on every scene:

- ``pipeline``: the seed pipeline as shipped, :meth:`perception.pipeline.Pipeline.default` (networks 1 and
  2 from ``perception/weights``, the seed decoder, the extended scene-type rule choosing network 1's model);
- ``oracle``: the same pipeline with the true maps and the true boxes (``perception.oracle``): the decoder
  alone;
- ``net-maps+true-boxes`` and ``true-maps+net-boxes``: one network replaced by the truth (which one fails?).
  They reuse the networks' outputs of ``pipeline``, so they cost one decoder run each.
- ``trace``: the tracing pipeline (beyond the seed), :class:`perception.trace_pipeline.TracePipeline` with
  the shipped rope-maps network (``perception/weights/rope.pt``) and the decoder settings tuned with it on
  the validation images; its boxes are the decoded crossings';
- ``trace-oracle``: the tracing decoder on the true rope maps (``perception.oracle.OracleRopeMaps``);
- ``trace+true-rope``, ``trace+true-ends``, ``trace+true-rope+ends``, ``trace+true-direction+overlap``: the
  tracing pipeline with those of the network's maps replaced by the true ones (which map fails?). They reuse
  the network's maps of ``trace``, so they cost one decoder run each.

Metrics (per scene in the JSON lines, aggregated in the tables):

- crossing precision / recall: the detector's boxes against the true boxes, IoU >= 0.5, greedy one-to-one
  matching in order of confidence (``det P/R``); and the same for the boxes the decoder kept as crossings
  (``xing P/R``).
- over/under: for each true crossing whose matched box the decoder kept, whether the decoded *over* passage
  is the true over passage. The passage is identified by its direction at the crossing: the decoded over
  tangent must be closer in (unsigned) direction to the true over tangent than to the true under tangent
  (the scenes' crossings are at 30 degrees or more, so the two are well apart).
- exact: the decoded diagram equals the true one up to relabelling: ``Diagram.canonical()`` equal (crossing
  sequences, over/under, signs, strand order and ends), as in ``tests/test_decoder.py``. ``exact~`` also
  allows another strand order or direction (``canonical(strand_order=True, reversal=True)``).
- hidden: whether an object hides part of a rope in the scene (:func:`rope_hidden`); the targets also give
  the one-rope exact match on the scenes where nothing is hidden.
- scene type: both rules' answers (``seed``, ``extended``) against the truth (one rope: ``one-rope``; two:
  ``two-rope``).
- latency of the whole ``pipeline`` call per 640x320 frame (``time.perf_counter``, after 3 warm-up frames,
  ``torch.set_num_threads(2)``), its network part (network 1, once or twice, and network 2) and the rest
  (the decoder), and the process CPU time of the call (``CPU ms``: with other work on the cores, wall time
  overstates; on two idle cores the call takes about CPU ms / 2 to CPU ms). For ``oracle`` the time is
  the decoder's alone.
- where the misses come from: scenes with a diagram at all, with the right number of ropes, of crossings,
  and the right ends.

Results go to ``data/bench-perception-results.jsonl``, one line per scene and configuration, keyed by the
weights' hash (and for the tracing configurations the hash of the tracer's code): a rerun skips what is done
for the same weights and code. Targets (issue 3): exact >= 90% for one
rope with <= 5 crossings, over/under >= 97%, <= 100 ms per frame.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import statistics
import sys
import time
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from perception.decoder import DecodeResult  # noqa: E402
from perception.oracle import OracleDetector, OracleGradient, OracleRopeMaps  # noqa: E402
from perception.pipeline import Pipeline  # noqa: E402
from perception.trace_pipeline import TracePipeline, decoder_for  # noqa: E402

SETS = ((1, "data/bench-test-1", 9001), (2, "data/bench-test-2", 9002))
RESULTS = "data/bench-perception-results.jsonl"
#: the tracing pipeline with some of the network's maps replaced by the true ones (which map fails?)
TRACE_SWAPS = {
    "trace+true-rope": ("rope",),
    "trace+true-ends": ("ends",),
    "trace+true-rope+ends": ("rope", "ends"),
    "trace+true-direction+overlap": ("direction", "overlap"),
}
CONFIGS = ("pipeline", "oracle", "net-maps+true-boxes", "true-maps+net-boxes", "trace", "trace-oracle", *TRACE_SWAPS)
NET_CONFIGS = ("pipeline", "net-maps+true-boxes", "true-maps+net-boxes")
ORACLE_CONFIGS = ("oracle", "trace-oracle")
ROPE_WEIGHTS = "rope.pt"
TRACER_CODE = ("tracer.py", "rope_maps.py", "trace_pipeline.py")
KINDS = ("one", "two-out", "two-in")
BINS = ((0, 2), (3, 5), (6, 8))
WEIGHT_FILES = ("gradient-1rope.pt", "gradient-2rope.pt", "detector.pt")
WARMUP = 3
SUMS = ("true", "boxes", "det_tp", "kept", "kept_tp", "ou_right", "ou_total", "exact", "exact_loose", "type_seed",
        "type_extended", "scene", "strands_ok", "count_ok", "ends_ok")  # fmt: skip


# ---------------------------------------------------------------------- metrics
def box_iou(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Pairwise IoU (n, m) of xyxy boxes ``a`` (n, 4) and ``b`` (m, 4)."""
    a = np.asarray(a, float).reshape(-1, 4)
    b = np.asarray(b, float).reshape(-1, 4)
    lt = np.maximum(a[:, None, :2], b[None, :, :2])
    rb = np.minimum(a[:, None, 2:], b[None, :, 2:])
    inter = np.clip(rb - lt, 0, None).prod(-1)
    area_a = np.clip(a[:, 2:] - a[:, :2], 0, None).prod(-1)
    area_b = np.clip(b[:, 2:] - b[:, :2], 0, None).prod(-1)
    return inter / np.maximum(area_a[:, None] + area_b[None, :] - inter, 1e-9)


def match_boxes(pred: np.ndarray, conf: Sequence[float], truth: np.ndarray, iou: float = 0.5) -> dict[int, int]:
    """Greedy one-to-one matching: predictions in order of confidence (best first) each take the free true
    box of highest IoU when it is >= ``iou``. Returns ``{prediction index: truth index}``."""
    pred = np.asarray(pred, float).reshape(-1, 4)
    truth = np.asarray(truth, float).reshape(-1, 4)
    if len(pred) == 0 or len(truth) == 0:
        return {}
    m = box_iou(pred, truth)
    used = np.zeros(len(truth), bool)
    out: dict[int, int] = {}
    for i in sorted(range(len(pred)), key=lambda k: -float(conf[k])):
        row = np.where(used, -1.0, m[i])
        j = int(np.argmax(row))
        if row[j] >= iou:
            used[j] = True
            out[i] = j
    return out


def _unsigned_cos(a: Sequence[float], b: Sequence[float]) -> float:
    na, nb = float(np.hypot(*a)), float(np.hypot(*b))
    return abs(float(a[0]) * b[0] + float(a[1]) * b[1]) / max(na * nb, 1e-12)


def over_is_right(decoded_over: Sequence[float], true_over: Sequence[float], true_under: Sequence[float]) -> bool:
    """Whether the decoded over passage's tangent is nearer in direction to the true over's than the under's."""
    return _unsigned_cos(decoded_over, true_over) > _unsigned_cos(decoded_over, true_under)


def rope_hidden(scene, mask: np.ndarray) -> bool:
    """Whether an object hides part of a rope: the true ropes, drawn with their widths, cover a patch of
    more than two rope widths squared that is over 3 px from every visible rope pixel."""
    import cv2

    from perception.rope_maps import direction_map

    if mask is None or not scene.ropes:
        return False
    drawn = direction_map(scene, np.shape(mask))[..., 2] > 0
    grown = cv2.dilate((np.asarray(mask) > 0).astype(np.uint8), np.ones((7, 7), np.uint8)) > 0
    n, _, stats, _ = cv2.connectedComponentsWithStats((drawn & ~grown).astype(np.uint8), connectivity=8)
    width = max(r.width for r in scene.ropes)
    return bool(n > 1 and (stats[1:, cv2.CC_STAT_AREA] > 2 * width * width).any())


def scene_metrics(result: DecodeResult, truth, kind: str) -> dict[str, Any]:
    """The per-scene metrics of one decode ``result`` (a :class:`DecodeResult` from :class:`Pipeline`) against
    the true :class:`~perception.scene.Scene` ``truth`` of a scene of ``kind``."""
    true_x = sorted(truth.crossings.values(), key=lambda c: c.label)
    true_boxes = np.array([c.box for c in true_x], float).reshape(-1, 4)
    boxes = [tuple(b) for b in result.details.get("boxes", [])]
    pred = np.array([b[:4] for b in boxes], float).reshape(-1, 4)
    conf = [b[4] for b in boxes]
    matched = match_boxes(pred, conf, true_boxes)
    labels = dict(result.labels) if result.scene is not None else {}
    kept = sorted(labels)  # box indices the decoder made crossings of
    kept_matched = {i: j for i, j in matched.items() if i in labels}
    ou_right = ou_total = 0
    for i, j in kept_matched.items():
        dec = result.scene.crossings[labels[i]]
        ou_total += 1
        ou_right += over_is_right(dec.over.tangent, true_x[j].over.tangent, true_x[j].under.tangent)
    exact = loose = strands_ok = count_ok = ends_ok = False
    n_decoded = None
    if result.scene is not None:
        d, t = result.scene.diagram, truth.diagram
        n_decoded = len(d)
        strands_ok = d.n_strands == t.n_strands
        count_ok = len(d) == len(t)
        ends_ok = strands_ok and all((a.head, a.tail) == (b.head, b.tail) for a, b in zip(d.strands, t.strands))
        exact = d.canonical() == t.canonical()
        # (another strand order or direction: only for few strands, the variants grow as n! 2^n)
        loose = exact or (
            d.n_strands <= 4
            and d.canonical(strand_order=True, reversal=True) == t.canonical(strand_order=True, reversal=True)
        )
    st = result.details.get("scene_type", {})
    want = "one-rope" if kind == "one" else "two-rope"
    return {
        "true": len(true_x),
        "boxes": len(boxes),
        "det_tp": len(matched),
        "kept": len(kept),
        "kept_tp": len(kept_matched),
        "ou_right": int(ou_right),
        "ou_total": int(ou_total),
        "scene": result.scene is not None,
        "decoded": n_decoded,
        "exact": bool(exact),
        "exact_loose": bool(loose),
        "strands_ok": bool(strands_ok),
        "count_ok": bool(count_ok),
        "ends_ok": bool(ends_ok),
        "type_seed": st.get("seed") == want,
        "type_extended": st.get("extended") == want,
        "n_ropes_used": result.details.get("n_ropes"),
        "code": result.scene.code if result.scene is not None else None,
        "true_code": truth.code,
        "warnings": len(result.warnings),
    }


# ---------------------------------------------------------------------- plug-ins for the configurations
class _Fixed:
    """A gradient mapper or detector that answers one image with a computed output (or computes it lazily)."""

    def __init__(self, fn) -> None:
        self.fn, self.out = fn, None

    def __call__(self, image: np.ndarray):
        if self.out is None:
            self.out = self.fn(image)
        return self.out


class _Timed:
    """Wraps a model: the time of each call is added to ``seconds``, its last output kept in ``last``."""

    def __init__(self, model) -> None:
        self.model, self.seconds, self.last = model, 0.0, None

    def __call__(self, image: np.ndarray):
        t = time.perf_counter()
        out = self.model(image)
        self.seconds += time.perf_counter() - t
        self.last = out
        return out


class _Truth:
    """The fields an oracle needs, from a dataset sample, with the scene's own boxes."""

    def __init__(self, sample) -> None:
        self.image, self.gradient, self.overlap, self.ends = sample.image, sample.gradient, sample.overlap, sample.ends
        self.mask, self.scene = sample.mask, sample.scene
        xs = sorted(sample.scene.crossings.values(), key=lambda c: c.label)
        self.boxes = np.array([c.box for c in xs], float).reshape(-1, 4)


def run_oracle(truth_sample) -> DecodeResult:
    """The decoder on the true maps and boxes, through the pipeline (extended rule on the true end map)."""
    oracle = OracleGradient(truth_sample)
    return Pipeline({1: oracle, 2: oracle}, OracleDetector(truth_sample))(truth_sample.image)


def run_oracle_timed(truth_sample) -> tuple[DecodeResult, dict[str, float]]:
    """:func:`run_oracle` and its time (the decoder's, as the oracles only look their answers up)."""
    t = time.perf_counter()
    res = run_oracle(truth_sample)
    ms = 1000 * (time.perf_counter() - t)
    return res, {"ms": ms, "net_ms": 0.0, "decoder_ms": ms}


def run_trace_oracle_timed(truth_sample) -> tuple[DecodeResult, dict[str, float]]:
    """The tracing decoder on the true rope maps, and its time (the maps are made before the clock starts)."""
    maps = OracleRopeMaps(truth_sample)(truth_sample.image)
    t = time.perf_counter()
    res = TracePipeline(lambda image: maps)(truth_sample.image)
    ms = 1000 * (time.perf_counter() - t)
    return res, {"ms": ms, "net_ms": 0.0, "decoder_ms": ms}


def run_trace(model, truth_sample) -> tuple[DecodeResult, dict[str, float]]:
    """The tracing pipeline with the shipped rope-maps network, timed (network and decoder apart)."""
    timed = _Timed(model)
    decoder = decoder_for(getattr(model, "config", {}))
    t0, c0 = time.perf_counter(), time.process_time()
    res = TracePipeline(timed, decoder)(truth_sample.image)
    total, cpu = time.perf_counter() - t0, time.process_time() - c0
    timing = {"ms": 1000 * total, "net_ms": 1000 * timed.seconds, "decoder_ms": 1000 * (total - timed.seconds),
              "cpu_ms": 1000 * cpu}  # fmt: skip
    return res, timing


def run_trace_swaps(maps, truth_sample, decoder, configs: Sequence[str]) -> dict[str, tuple[DecodeResult, dict]]:
    """The tracing decoder on the network's ``maps`` with the maps each configuration of :data:`TRACE_SWAPS`
    names replaced by the true ones."""
    import dataclasses

    true = OracleRopeMaps(truth_sample)(truth_sample.image)
    out = {}
    for config in configs:
        mixed = dataclasses.replace(maps, **{name: getattr(true, name) for name in TRACE_SWAPS[config]})
        out[config] = (TracePipeline(lambda image, m=mixed: m, decoder)(truth_sample.image), {})
    return out


def run_networks(models: Mapping[str, Any], truth_sample) -> dict[str, tuple[DecodeResult, dict[str, float]]]:
    """The shipped pipeline (timed) and the two mixed configurations, reusing its network outputs."""
    g1, g2, det = _Timed(models["g1"]), _Timed(models["g2"]), _Timed(models["det"])
    image = truth_sample.image
    t0, c0 = time.perf_counter(), time.process_time()
    res = Pipeline({1: g1, 2: g2}, det)(image)
    total, cpu = time.perf_counter() - t0, time.process_time() - c0
    nets = g1.seconds + g2.seconds + det.seconds
    timing = {"ms": 1000 * total, "net_ms": 1000 * nets, "decoder_ms": 1000 * (total - nets), "cpu_ms": 1000 * cpu}
    out = {"pipeline": (res, timing)}
    f1 = _Fixed(lambda im: g1.last if g1.last is not None else models["g1"](im))
    f2 = _Fixed(lambda im: g2.last if g2.last is not None else models["g2"](im))
    out["net-maps+true-boxes"] = (Pipeline({1: f1, 2: f2}, OracleDetector(truth_sample))(image), {})
    oracle = OracleGradient(truth_sample)
    boxes = list(det.last) if det.last is not None else []
    out["true-maps+net-boxes"] = (Pipeline({1: oracle, 2: oracle}, lambda im: boxes)(image), {})
    return out


# ---------------------------------------------------------------------- bookkeeping
def weights_info(weights_dir: Path) -> dict[str, Any] | None:
    """Names, sizes, times and a combined hash of the shipped weights; ``None`` when one is missing."""
    files = {}
    h = hashlib.sha1()
    for name in WEIGHT_FILES:
        p = weights_dir / name
        if not p.exists():
            return None
        cfg = p.with_suffix(".json")
        data = p.read_bytes() + (cfg.read_bytes() if cfg.exists() else b"")
        digest = hashlib.sha1(data).hexdigest()[:12]
        h.update(digest.encode())
        st = p.stat()
        files[name] = {"sha1": digest, "bytes": st.st_size,
                       "mtime": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime(st.st_mtime))}  # fmt: skip
    return {"hash": h.hexdigest()[:12], "files": files}


def read_results(path: Path) -> dict[tuple[str, str, str, str], dict[str, Any]]:
    """The JSON lines already written, keyed by (set, id, config, weights hash); later lines win."""
    out: dict[tuple[str, str, str, str], dict[str, Any]] = {}
    if not path.exists():
        return out
    for line in path.read_text().splitlines():
        try:
            r = json.loads(line)
        except json.JSONDecodeError:  # a line cut short by an interrupted run
            continue
        out[(r["set"], r["id"], r["config"], r["weights"])] = r
    return out


def _pct(a: float, b: float) -> str:
    return f"{100.0 * a / b:.1f}%" if b else "–"


def _ms(v: float | None) -> str:
    return f"{v:.0f}" if v is not None else "–"


def _frac(a: int, b: int) -> str:
    return f"{a}/{b} ({_pct(a, b)})" if b else "–"


def aggregate(rows: Iterable[Mapping[str, Any]]) -> dict[str, Any]:
    """Sums and rates over per-scene rows (micro-averaged precision, recall and over/under)."""
    rows = list(rows)
    s = {k: sum(int(r[k]) for r in rows) for k in SUMS}
    s["n"] = len(rows)
    ms = sorted(r["ms"] for r in rows if r.get("ms") is not None)
    s["ms_median"] = statistics.median(ms) if ms else None
    s["ms_p90"] = float(np.percentile(ms, 90)) if ms else None
    net = [r["net_ms"] for r in rows if r.get("net_ms") is not None]
    dec = [r["decoder_ms"] for r in rows if r.get("decoder_ms") is not None]
    s["net_median"] = statistics.median(net) if net else None
    s["dec_median"] = statistics.median(dec) if dec else None
    cpu = [r["cpu_ms"] for r in rows if r.get("cpu_ms") is not None]
    s["cpu_median"] = statistics.median(cpu) if cpu else None
    return s


def _groups(rows: Sequence[Mapping[str, Any]]) -> list[tuple[str, str, list[Mapping[str, Any]]]]:
    out = []
    for kind in KINDS:
        mine = [r for r in rows if r["kind"] == kind]
        if not mine:
            continue
        for lo, hi in BINS:
            sub = [r for r in mine if lo <= r["true"] <= hi]
            if sub:
                out.append((kind, f"{lo}-{hi}", sub))
        out.append((kind, "all", mine))
    out.append(("all", "all", list(rows)))
    return out


def table(rows: Sequence[Mapping[str, Any]], *, latency: bool) -> str:
    """A markdown table of one configuration's rows, split by kind and crossing count."""
    head = ["kind", "crossings", "scenes", "det P", "det R", "xing P", "xing R", "over/under", "exact", "exact~",
            "type seed", "type ext."]  # fmt: skip
    if latency:
        head += ["ms median", "ms p90", "nets / decoder ms", "CPU ms"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for kind, bin_, sub in _groups(rows):
        a = aggregate(sub)
        cells = [kind, bin_, str(a["n"]), _pct(a["det_tp"], a["boxes"]), _pct(a["det_tp"], a["true"]),
                 _pct(a["kept_tp"], a["kept"]), _pct(a["kept_tp"], a["true"]), _frac(a["ou_right"], a["ou_total"]),
                 _frac(a["exact"], a["n"]), _pct(a["exact_loose"], a["n"]), _pct(a["type_seed"], a["n"]),
                 _pct(a["type_extended"], a["n"])]  # fmt: skip
        if latency:
            cells += [
                _ms(a["ms_median"]),
                _ms(a["ms_p90"]),
                f"{_ms(a['net_median'])} / {_ms(a['dec_median'])}",
                _ms(a["cpu_median"]),
            ]
        if kind == "all" or bin_ == "all":
            cells = [f"**{c}**" for c in cells]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def diagnosis(rows_by_config: Mapping[str, Sequence[Mapping[str, Any]]]) -> str:
    """Where the misses come from, per configuration and kind: scenes with a diagram at all, the right number
    of ropes, of crossings, the right ends (free / out of view)."""
    head = ["config", "kind", "scenes", "a diagram", "ropes right", "crossing count right", "ends right", "exact"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for config, rows in rows_by_config.items():
        for kind in (*KINDS, "all"):
            sub = [r for r in rows if kind in ("all", r["kind"])]
            if not sub:
                continue
            a = aggregate(sub)
            n = a["n"]
            lines.append(f"| {config} | {kind} | {n} | {_pct(a['scene'], n)} | {_pct(a['strands_ok'], n)} | "
                         f"{_pct(a['count_ok'], n)} | {_pct(a['ends_ok'], n)} | {_pct(a['exact'], n)} |")  # fmt: skip
    return "\n".join(lines)


def _verdict(value: float, target: float) -> str:
    return "met" if value >= target else f"NOT met, short by {target - value:.1f} points"


def targets(rows_by_config: Mapping[str, Sequence[Mapping[str, Any]]]) -> list[str]:
    """One line per target of issue 3 and configuration: met or not, and by how much."""
    out = []
    for config, rows in rows_by_config.items():
        if not rows:
            continue
        one5 = aggregate(r for r in rows if r["kind"] == "one" and r["true"] <= 5)
        a = aggregate(rows)
        if one5["n"]:
            v = 100.0 * one5["exact"] / one5["n"]
            out.append(f"- {config}: exact match, one rope, <= 5 crossings: {v:.1f}% ({one5['exact']}/{one5['n']}); "
                       f"target >= 90%: {_verdict(v, 90)}")  # fmt: skip
        clear = aggregate(r for r in rows if r["kind"] == "one" and r["true"] <= 5 and r.get("hidden") is False)
        if clear["n"]:
            v = 100.0 * clear["exact"] / clear["n"]
            rest = _frac(one5["exact"] - clear["exact"], one5["n"] - clear["n"])
            out.append(f"  - of which no rope hidden by an object: {v:.1f}% ({clear['exact']}/{clear['n']}); "
                       f"some rope hidden: {rest}")  # fmt: skip
        if a["ou_total"]:
            v = 100.0 * a["ou_right"] / a["ou_total"]
            out.append(f"- {config}: over/under per decoded, matched crossing: {v:.1f}% "
                       f"({a['ou_right']}/{a['ou_total']}); target >= 97%: {_verdict(v, 97)}")  # fmt: skip
        if a["ms_median"] is not None and config in ("pipeline", "trace"):
            med, p90 = a["ms_median"], a["ms_p90"]
            verdict = "met" if med <= 100 else f"NOT met, {med / 100:.1f}x the budget"
            out.append(f"- {config}: latency per frame: median {med:.0f} ms, p90 {p90:.0f} ms; "
                       f"target <= 100 ms: {verdict} (median){'' if p90 <= 100 else '; p90 over'}")  # fmt: skip
    return out


# ---------------------------------------------------------------------- main
def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--count", type=int, default=150, help="scenes per rope count (default 150: 300 in all)")
    ap.add_argument("--quick", action="store_true", help="20 + 20 scenes")
    ap.add_argument("--results", default=RESULTS, help=f"JSON lines file (default {RESULTS})")
    ap.add_argument("--weights", default=str(ROOT / "perception" / "weights"), help="the shipped weights' folder")
    ap.add_argument("--configs", default=",".join(CONFIGS), help="comma-separated subset of " + ",".join(CONFIGS))
    ap.add_argument("--no-progress", action="store_true")
    ap.add_argument("--report-only", action="store_true", help="print the tables of what is in --results")
    args = ap.parse_args(argv)
    count = 20 if args.quick else args.count
    wanted = [c.strip() for c in args.configs.split(",") if c.strip()]
    bad = [c for c in wanted if c not in CONFIGS]
    if bad:
        ap.error(f"unknown configuration(s) {bad}; expected some of {CONFIGS}")

    import torch
    from tqdm import tqdm

    from perception.dataset import SynthDataset
    from perception.errors import WeightsError
    from perception.synth import write_dataset

    torch.set_num_threads(2)
    weights_dir = Path(args.weights)
    info = weights_info(weights_dir)
    models = None
    if any(c in NET_CONFIGS for c in wanted):
        if info is None:
            print(f"note: the shipped weights are incomplete in {weights_dir} (need {', '.join(WEIGHT_FILES)}): "
                  "running the oracle configuration only")  # fmt: skip
        else:
            try:
                from perception.models import load_detector, load_gradient_model

                models = {"g1": load_gradient_model(1, weights_dir / WEIGHT_FILES[0]),
                          "g2": load_gradient_model(2, weights_dir / WEIGHT_FILES[1]),
                          "det": load_detector(weights_dir / WEIGHT_FILES[2])}  # fmt: skip
            except WeightsError as e:
                print(f"note: the shipped weights do not load ({e}): running the oracle configuration only")
        if models is None:
            wanted = [c for c in wanted if c not in NET_CONFIGS]
    whash = info["hash"] if info is not None and models is not None else "none"
    rope_model, rhash = None, "none"
    if any(c == "trace" or c in TRACE_SWAPS for c in wanted):
        rope_path = weights_dir / ROPE_WEIGHTS
        try:
            from perception.models import load_rope_model

            rope_model = load_rope_model(rope_path)
            data = rope_path.read_bytes() + rope_path.with_suffix(".json").read_bytes()
            rhash = "rope-" + hashlib.sha1(data).hexdigest()[:12]
        except WeightsError as e:
            print(f"note: the rope-maps weights do not load ({e}): skipping the trace configurations")
            wanted = [c for c in wanted if c != "trace" and c not in TRACE_SWAPS]
    swap_decoder = decoder_for(getattr(rope_model, "config", {}))  # the trace+true-* configurations' decoder
    results_path = ROOT / args.results if not Path(args.results).is_absolute() else Path(args.results)
    results_path.parent.mkdir(parents=True, exist_ok=True)
    done = read_results(results_path)

    sets = []
    for ropes, folder, seed in SETS:
        path = ROOT / folder
        if not args.report_only:
            write_dataset(path, count, ropes=ropes, seed=seed, split="test", crossings=(0, 8),
                          progress=not args.no_progress)  # fmt: skip
        ds = SynthDataset(path)
        sets.append((folder, ds, [i for i in ds.ids if int(i) < count]))

    # the tracing configurations also depend on the decoder's code: a change to it redoes them
    code = hashlib.sha1(b"".join((ROOT / "perception" / f).read_bytes() for f in TRACER_CODE)).hexdigest()[:8]

    def key(folder: str, sid: str, config: str) -> tuple[str, str, str, str]:
        if config == "trace-oracle":
            return (folder, sid, config, f"tracer-{code}")
        if config == "trace" or config in TRACE_SWAPS:
            return (folder, sid, config, f"{rhash}-tracer-{code}")
        return (folder, sid, config, "none" if config in ORACLE_CONFIGS else whash)

    if not args.report_only:
        todo = [(folder, ds, sid) for folder, ds, ids in sets for sid in ids
                if any(key(folder, sid, c) not in done for c in wanted)]  # fmt: skip
        if todo and models is not None and any(c in NET_CONFIGS for c in wanted):
            warm = _Truth(sets[0][1].sample(sets[0][2][0]))
            for _ in range(WARMUP):
                run_networks(models, warm)
        if todo and rope_model is not None:
            warm = _Truth(sets[0][1].sample(sets[0][2][0]))
            for _ in range(WARMUP):
                run_trace(rope_model, warm)
        with results_path.open("a") as fh:
            for folder, ds, sid in tqdm(todo, desc="bench", unit="scene", disable=args.no_progress):
                sample = ds.sample(sid)
                truth = _Truth(sample)
                kind = sample.meta.get("kind", "one" if ds.manifest["options"]["ropes"] == 1 else "two-?")
                runs: dict[str, tuple[DecodeResult, dict[str, float]]] = {}
                hidden = rope_hidden(truth.scene, truth.mask)
                if "oracle" in wanted and key(folder, sid, "oracle") not in done:
                    runs["oracle"] = run_oracle_timed(truth)
                if "trace-oracle" in wanted and key(folder, sid, "trace-oracle") not in done:
                    runs["trace-oracle"] = run_trace_oracle_timed(truth)
                if "trace" in wanted and key(folder, sid, "trace") not in done:
                    runs["trace"] = run_trace(rope_model, truth)
                swaps = [c for c in wanted if c in TRACE_SWAPS and key(folder, sid, c) not in done]
                if swaps:
                    maps = runs["trace"][0].details["rope_maps"] if "trace" in runs else rope_model(sample.image)
                    runs.update(run_trace_swaps(maps, truth, swap_decoder, swaps))
                if any(c in NET_CONFIGS and key(folder, sid, c) not in done for c in wanted):
                    runs.update({c: v for c, v in run_networks(models, truth).items() if c in wanted})
                for config, (res, timing) in runs.items():
                    row = {"set": folder, "id": sid, "config": config, "weights": key(folder, sid, config)[3],
                           "kind": kind, "hidden": hidden, **scene_metrics(res, truth.scene, kind),
                           **timing}  # fmt: skip
                    done[key(folder, sid, config)] = row
                    fh.write(json.dumps(row) + "\n")
                fh.flush()

    rows_by_config: dict[str, list[dict[str, Any]]] = {}
    hidden_of: dict[tuple[str, str], bool] = {}  # rows written before the field existed get it here
    for config in CONFIGS:
        rows = []
        for folder, ds, ids in sets:
            for sid in ids:
                row = done.get(key(folder, sid, config))
                if row is None:
                    continue
                if "hidden" not in row:
                    if (folder, sid) not in hidden_of:
                        sample = ds.sample(sid)
                        hidden_of[folder, sid] = rope_hidden(sample.scene, sample.mask)
                    row = {**row, "hidden": hidden_of[folder, sid]}
                rows.append(row)
        rows_by_config[config] = rows
    print(f"\nweights: {weights_dir} hash {whash}; rope-maps network {rhash}")
    if info is not None:
        for name, f in info["files"].items():
            print(f"  {name}: sha1 {f['sha1']} ({f['bytes']} bytes, {f['mtime']})")
    for config, rows in rows_by_config.items():
        if rows:
            print(f"\n### {config} ({len(rows)} scenes)\n")
            print(table(rows, latency=config in ("pipeline", "oracle", "trace", "trace-oracle")))
    if any(rows_by_config.values()):
        print("\n### where the misses come from\n")
        print(diagnosis({c: r for c, r in rows_by_config.items() if r}))
    print("\nTargets (issue 3):")
    for line in targets(rows_by_config):
        print(line)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
