"""One synthetic scene from a seed, and the dataset writer (deterministic, resumable).

Scene ``i`` of a dataset with seed ``S`` uses ``numpy.random.default_rng(SeedSequence(S, spawn_key=(i,)))``
(the ``i``-th child of ``SeedSequence(S).spawn``), so a scene depends only on ``(S, i)`` and the options:
the same command gives identical files, and a resumed run gives the files of an uninterrupted one.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from perception.encoding import canonical_order
from perception.errors import PerceptionError
from perception.scene import IMAGE_SIZE, Scene
from perception.synth import backgrounds as bgs
from perception.synth import distractors as dis
from perception.synth.curves import make_curves
from perception.synth.effects import apply_effects
from perception.synth.rope import random_style, rasterise, shade_layer
from perception.synth.truth import (
    crossing_box,
    end_map,
    gradient_map,
    instance_mask,
    overlap_map,
    yolo_lines,
)

__all__ = ["SynthScene", "generate_scene", "write_dataset", "KINDS", "SPLITS", "FORMAT_VERSION", "SUBDIRS"]

KINDS = ("one", "two-out", "two-in")
SPLITS = ("train", "train-wide", "train-wider", "train-round", "test")
_POOLS = {  # split: (background families, distractor kinds); a family named k times is drawn k times as often
    "train": (bgs.TRAIN_FAMILIES, dis.TRAIN_DISTRACTORS),
    "train-wide": (bgs.TRAIN_FAMILIES + bgs.WIDE_FAMILIES, dis.TRAIN_DISTRACTORS + dis.WIDE_DISTRACTORS),
    "train-wider": (  # half the scenes on doodled cloth
        bgs.TRAIN_FAMILIES + bgs.WIDE_FAMILIES + bgs.WIDER_FAMILIES * 5,
        dis.TRAIN_DISTRACTORS + dis.WIDE_DISTRACTORS,
    ),
    "train-round": (  # plates and rolls of tape: most objects drawn are round
        bgs.TRAIN_FAMILIES + bgs.WIDE_FAMILIES,
        dis.TRAIN_DISTRACTORS + dis.WIDE_DISTRACTORS + dis.ROUND_DISTRACTORS * 3,
    ),
    "test": (bgs.TEST_FAMILIES, dis.TEST_DISTRACTORS),
}
FORMAT_VERSION = "untangle.synth/1"
SUBDIRS = ("images", "gradient", "overlap", "masks", "ends", "labels", "scenes")


@dataclass(frozen=True)
class SynthScene:
    """A rendered scene and its ground truth (all arrays (H, W[, 3]) uint8, RGB)."""

    image: np.ndarray
    gradient: np.ndarray
    overlap: np.ndarray
    mask: np.ndarray
    ends: np.ndarray
    scene: Scene
    meta: dict[str, Any]

    @property
    def boxes(self) -> np.ndarray:
        """The crossing boxes (n, 4) as pixel ``x0, y0, x1, y1`` in label order."""
        return np.array([self.scene.crossings[k].box for k in sorted(self.scene.crossings)], float).reshape(-1, 4)


def _crossing_range(crossings: int | Sequence[int]) -> tuple[int, int]:
    if isinstance(crossings, (int, np.integer)):
        lo = hi = int(crossings)
    else:
        vals = list(crossings)
        if len(vals) != 2:
            raise PerceptionError(f"crossings must be an int or a (low, high) pair, got {crossings!r}")
        lo, hi = int(vals[0]), int(vals[1])
    if not 0 <= lo <= hi <= 8:
        raise PerceptionError(f"crossings must lie in 0..8 with low <= high, got {lo}..{hi}")
    return lo, hi


def generate_scene(
    seed: int | np.random.Generator,
    *,
    kind: str = "one",
    crossings: int | Sequence[int] = (0, 8),
    split: str = "train",
    backgrounds: str | Path | list[Path] | None = None,
) -> SynthScene:
    """One scene of ``kind`` ("one", "two-out", "two-in") with a crossing count drawn from ``crossings``.

    ``split`` picks the background families and distractor kinds: "train", "train-wide" (the training ones
    plus pinstriped cloth and slatted trays), "train-wider" (those, half the scenes on doodled cloth),
    "train-round" (the train-wide ones, most objects plates and rolls of tape) or "test" (disjoint from all);
    ``backgrounds`` (a folder of photos, or a list of their paths) replaces the procedural cloths.
    """
    if kind not in KINDS:
        raise PerceptionError(f"unknown scene kind {kind!r}: expected one of {', '.join(KINDS)}")
    if split not in SPLITS:
        raise PerceptionError(f"split must be one of {', '.join(SPLITS)}, got {split!r}")
    lo, hi = _crossing_range(crossings)
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    photos = bgs.load_photos(backgrounds) if isinstance(backgrounds, (str, Path)) else backgrounds
    size = IMAGE_SIZE
    w_img, h_img = size
    n_ropes = 1 if kind == "one" else 2

    # -------------------------------------------------------------- geometry
    last_err: Exception | None = None
    for _ in range(6 if lo != hi else 3):
        n_cross = int(rng.integers(lo, hi + 1))
        base_w = rng.uniform(6.0, 16.0)
        widths = [float(np.clip(base_w * rng.uniform(0.85, 1.15), 6.0, 16.0)) for _ in range(n_ropes)]
        try:
            curves = make_curves(rng, kind=kind, crossings=n_cross, widths=widths, size=size, max_tries=250)
        except PerceptionError as e:
            last_err = e
            continue
        polys = canonical_order(curves.polylines)
        order = [_match(p, curves.polylines) for p in polys]
        widths = [curves.widths[k] for k in order]
        end = "out_of_view" if kind == "two-out" else "free"
        scene = Scene.from_polylines(polys, widths=widths, ends=[(end, end)] * n_ropes, image_size=size)
        if len(scene.crossings) == n_cross:
            break
        last_err = PerceptionError(f"the exact crossing finder found {len(scene.crossings)}, not {n_cross}")
    else:
        raise PerceptionError(f"could not make a {kind!r} scene with {lo}..{hi} crossings: {last_err}")
    crossings_fixed = {}
    for label, c in scene.crossings.items():
        box = crossing_box(
            c.centre, c.over.tangent, c.under.tangent, widths[c.over.strand], widths[c.under.strand], size
        )
        crossings_fixed[label] = dataclasses.replace(c, box=box)
    scene = Scene(scene.diagram, scene.ropes, crossings_fixed, image_size=size, source="ground-truth")

    # -------------------------------------------------------------- rope layers and truth
    lower, lifted = rasterise(polys, widths, size)
    lengths = [r.length for r in scene.ropes]
    rope_any = lower.inside | lifted.inside
    end_discs = []
    if kind != "two-out":
        for p, wd in zip(polys, widths):
            end_discs += [(p[0, 0], p[0, 1], wd), (p[-1, 0], p[-1, 1], wd)]
    keep_out = np.zeros((h_img, w_img), np.uint8)
    for c in scene.crossings.values():
        x0, y0, x1, y1 = c.box
        cv2.rectangle(keep_out, (int(x0) - 4, int(y0) - 4), (int(math.ceil(x1)) + 4, int(math.ceil(y1)) + 4), 1, -1)
    for x, y, r in end_discs:
        cv2.circle(keep_out, (int(x), int(y)), int(2 * r + 6), 1, -1)

    # -------------------------------------------------------------- background, objects, ropes
    if photos:
        bg, family = bgs.photo_background(rng, photos, size)
        family = f"photo:{family}"
    else:
        fams = _POOLS[split][0]
        family = fams[int(rng.integers(len(fams)))]
        bg = bgs.procedural(rng, family, size)
    kinds_pool = _POOLS[split][1]
    n_obj = int(rng.choice([0, 1, 1, 2, 2, 3]))
    want = [kinds_pool[int(rng.integers(len(kinds_pool)))] for _ in range(n_obj)]
    o_rgb, o_cov, o_height, placed = dis.place_objects(rng, want, keep_out.astype(bool), rope_any)
    covered = o_cov > 0.5

    styles = [random_style(rng, wd) for wd in widths]
    light_angle = rng.uniform(0, 2 * math.pi)
    light = (math.cos(light_angle), math.sin(light_angle))
    img = bg.copy()
    rope_h = np.zeros((h_img, w_img), np.float32)
    for level, layer in ((1.0, lower), (2.0, lifted)):
        col, al = shade_layer(layer, styles, widths, light, rng)
        img = img * (1 - al[..., None]) + col * al[..., None]
        rope_h = np.where(al > 0.5, level, rope_h)
    img = img * (1 - o_cov[..., None]) + o_rgb * o_cov[..., None]
    # shadows: a height map shifted away from the light and blurred, minus the height where it falls
    heights = np.where(o_cov > 0.5, o_height, rope_h)
    shade = np.zeros((h_img, w_img), np.float32)
    for scale, blur, strength, hmap in ((3.0, 2.0, 0.32, rope_h), (9.0, 6.0, 0.10, heights)):
        m = np.float32([[1, 0, -light[0] * scale], [0, 1, -light[1] * scale]])
        shifted = cv2.warpAffine(hmap, m, (w_img, h_img), flags=cv2.INTER_LINEAR, borderValue=0)
        cast = np.clip(cv2.GaussianBlur(shifted, (0, 0), blur) - heights, 0, 2)
        shade += strength * cast
    img = img * (1 - np.clip(shade, 0, 0.7))[..., None]
    image, effects = apply_effects(rng, img)

    n_enc = 1 if n_ropes == 1 else 2
    gradient = gradient_map(lower, lifted, lengths, n_enc, covered)
    mask = instance_mask(lower, lifted, covered)
    overlap = overlap_map(lower, lifted, widths)
    ends = end_map(end_discs, size)
    meta = {
        "seed": None if isinstance(seed, np.random.Generator) else int(seed),
        "kind": kind,
        "split": split,
        "n_ropes": n_ropes,
        "crossings": len(scene.crossings),
        "background": family,
        "distractors": placed,
        "rope_widths": [round(wd, 3) for wd in widths],
        "rope_colours": [[int(round(v * 255)) for v in st.rgb] for st in styles],
        "rope_families": [st.family for st in styles],
        "effects": effects,
    }
    return SynthScene(image, gradient, overlap, mask, ends, scene, meta)


def _match(p: np.ndarray, originals: list[np.ndarray]) -> int:
    for k, q in enumerate(originals):
        if len(q) == len(p) and (np.array_equal(q, p) or np.array_equal(q[::-1], p)):
            return k
    raise PerceptionError("internal: an oriented rope matches none of the generated ropes")


# ---------------------------------------------------------------------------------------------- dataset


def _options(ropes: int, seed: int, split: str, backgrounds: Any, crossings: tuple[int, int], kinds: Any) -> dict:
    return {
        "ropes": ropes,
        "seed": seed,
        "split": split,
        "backgrounds": str(Path(backgrounds).resolve()) if backgrounds is not None else None,
        "crossings": list(crossings),
        "kinds": list(kinds),
    }


def _paths(out: Path, sid: str) -> dict[str, Path]:
    return {
        "images": out / "images" / f"{sid}.png",
        "gradient": out / "gradient" / f"{sid}.png",
        "overlap": out / "overlap" / f"{sid}.png",
        "masks": out / "masks" / f"{sid}.png",
        "ends": out / "ends" / f"{sid}.png",
        "labels": out / "labels" / f"{sid}.txt",
        "scenes": out / "scenes" / f"{sid}.json",
    }


def _atomic_write(path: Path, data: bytes) -> None:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_bytes(data)
    os.replace(tmp, path)


def _png(arr: np.ndarray) -> bytes:
    a = arr[..., ::-1] if arr.ndim == 3 else arr
    ok, buf = cv2.imencode(".png", np.ascontiguousarray(a))
    if not ok:
        raise PerceptionError("PNG encoding failed")
    return buf.tobytes()


def _scene_kind(rng: np.random.Generator, ropes: int, kinds: Sequence[str]) -> str:
    if len(kinds) == 1:
        return kinds[0]
    if ropes == 2 and tuple(kinds) == ("two-out", "two-in"):
        return "two-out" if rng.random() < 2 / 3 else "two-in"
    return kinds[int(rng.integers(len(kinds)))]


def _make_one(job: tuple) -> tuple[int, dict[str, bytes]]:
    i, seed, ropes, kinds, crossings, split, photos = job
    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(i,)))
    kind = _scene_kind(rng, ropes, kinds)
    sc = generate_scene(rng, kind=kind, crossings=crossings, split=split, backgrounds=photos)
    meta = dict(sc.meta, seed=[seed, i], id=f"{i:06d}")
    obj = sc.scene.to_json()
    obj["meta"] = meta
    return i, {
        "images": _png(sc.image),
        "gradient": _png(sc.gradient),
        "overlap": _png(sc.overlap),
        "masks": _png(sc.mask),
        "ends": _png(sc.ends),
        "labels": yolo_lines(sc.scene).encode(),
        "scenes": (json.dumps(obj, indent=1) + "\n").encode(),
    }


def write_dataset(
    out: str | Path,
    count: int,
    *,
    ropes: int = 1,
    seed: int = 0,
    split: str = "train",
    backgrounds: str | Path | None = None,
    crossings: int | Sequence[int] = (0, 8),
    kinds: Sequence[str] | None = None,
    workers: int = 1,
    progress: bool = True,
) -> Path:
    """Write ``count`` scenes to ``out`` (see docs/synthetic.md for the layout); resumes an interrupted run.

    ``ropes`` 1 gives kind "one"; 2 gives "two-out" (about 2/3) and "two-in". Scenes whose files are all
    present are skipped (the scene JSON is written last, as the commit marker). A folder written with
    other options is refused. ``workers`` > 1 renders in parallel; the files are the same.
    """
    from tqdm import tqdm

    if ropes not in (1, 2):
        raise PerceptionError(f"ropes must be 1 or 2, got {ropes!r}")
    if not isinstance(count, int) or count < 0:
        raise PerceptionError(f"count must be a non-negative integer, got {count!r}")
    if kinds is None:
        kinds = ("one",) if ropes == 1 else ("two-out", "two-in")
    kinds = tuple(kinds)
    for k in kinds:
        if k not in KINDS or (k == "one") != (ropes == 1):
            raise PerceptionError(f"kind {k!r} does not fit ropes={ropes}")
    lo_hi = _crossing_range(crossings)
    photos = bgs.load_photos(backgrounds) if backgrounds is not None else None
    if split not in SPLITS:
        raise PerceptionError(f"split must be one of {', '.join(SPLITS)}, got {split!r}")
    out = Path(out)
    opts = _options(ropes, int(seed), split, backgrounds, lo_hi, kinds)
    manifest_path = out / "manifest.json"
    if manifest_path.exists():
        try:
            old = json.loads(manifest_path.read_text())
        except json.JSONDecodeError as e:
            raise PerceptionError(f"{manifest_path} is not valid JSON: {e}") from None
        if old.get("version") != FORMAT_VERSION or old.get("options") != opts:
            raise PerceptionError(
                f"{out} holds a dataset written with other options ({old.get('options')}); "
                f"refusing to mix it with {opts}: use a new folder"
            )
    for sub in SUBDIRS:
        (out / sub).mkdir(parents=True, exist_ok=True)
    old_count = json.loads(manifest_path.read_text()).get("count", 0) if manifest_path.exists() else 0
    manifest = {"version": FORMAT_VERSION, "options": opts, "count": max(count, old_count)}
    _atomic_write(manifest_path, (json.dumps(manifest, indent=1) + "\n").encode())
    todo = [i for i in range(count) if not all(p.exists() for p in _paths(out, f"{i:06d}").values())]
    jobs = [(i, int(seed), ropes, kinds, lo_hi, split, photos) for i in todo]
    bar = tqdm(total=count, initial=count - len(todo), disable=not progress, desc="synth", unit="scene")

    def commit(i: int, files: dict[str, bytes]) -> None:
        paths = _paths(out, f"{i:06d}")
        paths["scenes"].unlink(missing_ok=True)  # the marker goes first, so a half-written scene is redone
        for key in SUBDIRS:
            _atomic_write(paths[key], files[key])
        bar.update(1)

    if workers > 1 and len(jobs) > 1:
        import multiprocessing as mp

        with mp.get_context("spawn").Pool(workers) as pool:
            for i, files in pool.imap_unordered(_make_one, jobs):
                commit(i, files)
    else:
        for job in jobs:
            commit(*_make_one(job))
    bar.close()
    return out
