"""``--set MODULE.NAME=VALUE`` for the bench scripts: run a benchmark with a module constant changed.

A setting is applied in the process that runs the code (a spawned worker applies it again), and the
settings are part of a result's identity, so a rerun with other settings does not count old results.
"""

from __future__ import annotations

import importlib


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
