"""Progress bars on stderr (tqdm): drawn only on a terminal, never with ``--quiet``."""

from __future__ import annotations

import sys

from tqdm import tqdm


def bar(total: int, label: str, *, quiet: bool = False, unit: str = "frame") -> tqdm:
    """A bar for ``total`` steps of ``unit`` labelled ``label``; silent when ``quiet`` or when
    stderr is not a terminal. Call ``update()`` per step and ``close()`` at the end (or use it
    as a context manager)."""
    return tqdm(
        total=total,
        desc=label,
        unit=unit,
        file=sys.stderr,
        disable=True if quiet else None,  # None: tqdm draws only if the file is a terminal
        mininterval=0.1,
        dynamic_ncols=True,
    )
