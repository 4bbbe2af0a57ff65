"""``--set MODULE.NAME=VALUE`` for the bench scripts: run a benchmark with a module constant changed.

A setting is applied in the process that runs the code (a spawned worker applies it again), and the
settings are part of a result's identity, so a rerun with other settings does not count old results.
"""

from __future__ import annotations

import importlib
from collections.abc import Iterator
from contextlib import contextmanager


def apply(items: list[str]) -> None:
    """Set each ``MODULE.NAME=VALUE`` (the value cast to the constant's type; booleans as true/false/1/0).

    Raises ValueError naming the item when the module or constant does not exist or the value does not cast.
    """
    for item in items:
        name, eq, value = item.partition("=")
        module, _, const = name.rpartition(".")
        if not eq or not module:
            raise ValueError(f"--set {item}: expected MODULE.NAME=VALUE")
        try:
            mod = importlib.import_module(module)
            old = getattr(mod, const)
            if isinstance(old, bool):  # bool("False") is True
                if value.lower() not in ("true", "false", "1", "0"):
                    raise ValueError(f"{value!r} is not true or false")
                setattr(mod, const, value.lower() in ("true", "1"))
            else:
                setattr(mod, const, type(old)(value))
        except (ImportError, AttributeError, ValueError, TypeError) as e:
            raise ValueError(f"--set {item}: {e}") from None


@contextmanager
def applied(items: list[str]) -> Iterator[None]:
    """:func:`apply` ``items`` for the block, then put every constant back as it was (also on an error)."""
    saved = []
    try:
        for item in items:
            module, _, const = item.partition("=")[0].rpartition(".")
            mod = importlib.import_module(module)
            saved.append((mod, const, getattr(mod, const)))
    except (ImportError, AttributeError, ValueError) as e:
        raise ValueError(f"--set {item}: {e}") from None
    try:
        apply(items)
        yield
    finally:
        for mod, const, value in reversed(saved):
            setattr(mod, const, value)
