"""Rehearsal: the loop tries its best candidate moves on a twin of the perceived scene, then makes the one that
did best there.

The candidates are the first moves of the cheapest plans (:func:`robot.choice.ranked_moves`), in the arm's
order, that the arm has a joint path for; all of them start a cheapest plan (or, from a diagram where moves
failed before, one dearer by the loop's failure memory), so the planner has no reason to prefer one, and how a
rope answers a pull is what the diagram cannot say. Each is
carried out on a twin (:func:`robot.sim.twin.build_twin`: the scene's ropes laid where they were seen, so a
twin of a misread scene is as wrong as the reading), with the same joint path the arm would follow, from the
same saved state. A rehearsal is judged by the twin's diagram afterwards (:class:`Outcome`): no simulation
problem, then the fewest crossings left to remove, where a rope dragged partly out of view counts the crossings
of the twin's whole ropes and, when there are any, one more for the move that draws it back into view (none
left is done: the loop checks the whole ropes); of equals, one in view, then the arm's order. The loop stops at
the first rehearsal that leaves the crossings its move was planned to leave; when none of the candidates does,
it goes on with other grasps of the same moves (:data:`REHEARSE_VARIANTS`) and, where a pull was cut short by
the view or the arm's reach, with carries of the rope toward the middle (:data:`robot.loop.REHEARSE_ROOM_KEPT`).
The rope is chaotic
(the same pull from the same state can leave 1 or 2 crossings), so a rehearsal is a sample of what the move
does, not a promise.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

from perception.scene import Scene
from robot.errors import RobotError

__all__ = [
    "REHEARSE",
    "REHEARSE_CROSSINGS",
    "REHEARSE_VARIANTS",
    "VIEW_MOVE_CROSSINGS",
    "Outcome",
    "rehearse",
    "best",
    "draw_rehearsals",
]

#: how many candidate moves (the first the arm can do, in its order) the loop rehearses on a twin before it
#: makes one; 0 or 1: no rehearsal (the first candidate is made)
REHEARSE = 3
#: ... in diagrams of at most this many crossings: the end game, where a tangle brought down to one or two
#: crossings has long, curled end segments and most moves leave the crossing where it was (session 13: from
#: one crossing 10 of 40 moves removed it), while from more crossings most moves make fewer (64%), and each
#: rehearsal costs some 5-10 s
REHEARSE_CROSSINGS = 2
#: when none of those left the twin with the crossings its move was planned to leave, up to this many other grasps
#: of the same moves (:func:`robot.choice.grasp_variants`: the other construction, a longer pull) are rehearsed
#: too, until one does; 0: none
REHEARSE_VARIANTS = 6
#: a rehearsal that drags a rope partly out of view and leaves crossings counts this many more: the move that
#: draws the rope back into view (``VIEW``, docs/untangling.md), which changes no crossing. Before session 28 such
#: a rehearsal came after every one in view, so a pull that left 3 crossings in view was made rather than one
#: that cleared the rope and dragged its end out of view (6 crossings seed 1014, at one crossing; in 12 of the 174
#: rehearsed steps of session 27's 72 episodes, seeds 1006-1017, progress was made only out of view)
VIEW_MOVE_CROSSINGS = 1


@dataclass(frozen=True)
class Outcome:
    """What one rehearsed move left in the twin: its diagram's ``crossings`` (None when it could not be
    seen), whether a rope was dragged partly out of view (``left_view``) and then how often the twin's whole
    ropes cross, in view and out of it (``whole_crossings``; None when not counted), the simulation
    ``problem`` that stopped it (None when it ran), the diagram's Gauss code, the rehearsal's wall time and,
    when asked for, the camera's ``image`` of the twin afterwards (RGB; not in the JSON)."""

    crossings: int | None
    left_view: bool = False
    problem: str | None = None
    code: str | None = None
    wall_s: float = 0.0
    image: Any = field(default=None, compare=False, repr=False)
    whole_crossings: int | None = None

    def left(self) -> float:
        """The crossings the move leaves the loop to remove: those seen; for a rope dragged out of view those of
        the whole ropes (the ones seen when not counted), plus :data:`VIEW_MOVE_CROSSINGS` unless there are none;
        infinite after a simulation problem or when nothing could be seen."""
        if self.problem is not None or self.crossings is None:
            return math.inf
        if not self.left_view:
            return float(self.crossings)
        if self.whole_crossings == 0:  # nothing crosses, in view or out of it: done
            return 0.0
        whole = self.crossings if self.whole_crossings is None else self.whole_crossings
        return float(whole + VIEW_MOVE_CROSSINGS)

    def reached(self, crossings: int) -> bool:
        """Whether the rehearsal ran and left the loop at most ``crossings`` crossings to remove (:meth:`left`)."""
        return self.left() <= crossings

    def key(self) -> tuple[bool, float, bool]:
        """Sort key, best first: no problem, the fewest crossings left (:meth:`left`), in view."""
        return (self.problem is not None, self.left(), self.left_view)

    def to_json(self) -> dict[str, Any]:
        """The outcome as JSON-ready values (``whole_crossings`` only when counted)."""
        out: dict[str, Any] = {
            "crossings": self.crossings,
            "left_view": self.left_view,
            "problem": self.problem,
            "code": self.code,
            "wall_s": round(self.wall_s, 2),
        }
        if self.whole_crossings is not None:
            out["whole_crossings"] = self.whole_crossings
        return out


def rehearse(
    scene: Scene,
    world: Any,
    options: Iterable[Any],
    run: Callable[[Any, Any], None],
    *,
    pictures: bool = False,
    enough: Callable[[Any, Outcome], bool] | None = None,
) -> list[Outcome]:
    """Rehearse each of ``options`` on a twin of ``scene`` (built from ``world``'s ropes), every one from the
    twin's state as built: ``run(twin, option)`` carries it out (and lets the rope
    settle; a RobotError is the rehearsal's problem); with ``pictures`` each outcome holds the camera's image
    of the twin afterwards. ``enough(option, outcome)``, when given, stops the rehearsals after the first
    outcome it accepts (``options`` is drawn from only as far as needed, so it may be a generator). Returns
    one :class:`Outcome` per option rehearsed, in order; raises :class:`robot.sim.twin.TwinError` when no
    faithful twin can be made."""
    from knotcore.notation import format as format_code
    from robot.loop import PerceptionFailure, _failure_kind, _has_out_of_view_end, scene_from_world, world_crossings
    from robot.sim.twin import build_twin

    twin = build_twin(scene, world)
    try:
        start = twin.snapshot()
        out_before = _has_out_of_view_end(scene.diagram)
        outcomes = []
        for option in options:
            t0 = time.perf_counter()
            twin.restore(start)
            try:
                run(twin, option)
            except RobotError as e:
                image = _picture(twin) if pictures else None
                outcome = Outcome(None, problem=_failure_kind(e), wall_s=time.perf_counter() - t0, image=image)
            else:
                image = _picture(twin) if pictures else None
                try:
                    seen = scene_from_world(twin).diagram
                except PerceptionFailure:
                    outcome = Outcome(None, left_view=True, wall_s=time.perf_counter() - t0, image=image)
                else:
                    left = _has_out_of_view_end(seen) and not out_before
                    whole = world_crossings(twin) if left else None  # the ropes lay wholly in view: count them all
                    code = format_code(seen, "gauss")
                    wall = time.perf_counter() - t0
                    outcome = Outcome(len(seen), left, code=code, wall_s=wall, image=image, whole_crossings=whole)
            outcomes.append(outcome)
            if enough is not None and enough(option, outcome):
                break
        return outcomes
    finally:
        twin.close()


def _picture(twin: Any) -> Any:
    """The twin as the camera sees it, the hand opened and put out of view at once."""
    from robot.sim.render import render
    from robot.sim.world import PARK_Q

    twin.release()
    twin.put_arm(PARK_Q)
    return render(twin).rgb[..., :3]


def draw_rehearsals(outcomes: Sequence[Outcome], labels: Sequence[str], made: int, *, per_row: int = 3) -> Any:
    """The twin's camera image after each rehearsal at half size, ``per_row`` side by side in rows, each
    captioned with its move (``labels``) and what it left; the one ``made`` framed in green. None when no
    outcome has an image."""
    import cv2
    import numpy as np

    tiles = []
    for k, (o, label) in enumerate(zip(outcomes, labels)):
        if o.image is None:
            continue
        tile = cv2.resize(
            np.ascontiguousarray(o.image, dtype=np.uint8), None, fx=0.5, fy=0.5, interpolation=cv2.INTER_AREA
        )
        seen = "no rope in view" if o.crossings is None else f"{o.crossings} crossing(s)"
        left = o.problem or seen + (", rope out of view" if o.left_view and o.crossings is not None else "")
        for row, text in enumerate((f"{label}", f"-> {left}" + ("  (made)" if k == made else ""))):
            cv2.putText(tile, text, (4, 14 + 14 * row), cv2.FONT_HERSHEY_SIMPLEX, 0.4, (0, 0, 0), 1, cv2.LINE_AA)
        colour = (40, 170, 40) if k == made else (200, 200, 200)
        tiles.append(cv2.copyMakeBorder(tile, 3, 3, 3, 3, cv2.BORDER_CONSTANT, value=colour))
    if not tiles:
        return None
    blank = np.full_like(tiles[0], 255)
    rows = [tiles[k : k + per_row] for k in range(0, len(tiles), per_row)]
    if len(rows) > 1:
        rows[-1] = rows[-1] + [blank] * (per_row - len(rows[-1]))
    return np.concatenate([np.concatenate(row, axis=1) for row in rows], axis=0)


def best(outcomes: Sequence[Outcome]) -> int:
    """The index of the best outcome (:meth:`Outcome.key`; the first of equals)."""
    return min(range(len(outcomes)), key=lambda i: (outcomes[i].key(), i))
