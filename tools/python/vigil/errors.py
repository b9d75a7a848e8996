"""Errors shown to the user by the command line."""

import math


class UserError(Exception):
    """A problem with the user's input or machine, printed without a traceback.

    ``exit_code`` is 2 for bad input (the default) and 1 for a failed check.
    """

    def __init__(self, message: str, exit_code: int = 2):
        super().__init__(message)
        self.exit_code = exit_code


def finite_fields(option: str, text: str, names: tuple[str, ...]) -> list[float]:
    """The comma-separated finite numbers of ``option``'s value ``text``, one per name in
    ``names``; ValueError naming the option and the field otherwise."""
    parts = [p.strip() for p in text.split(",")]
    if len(parts) != len(names):
        raise ValueError(
            f"{option} {text}: expected {','.join(names)} ({len(names)} numbers), got {len(parts)}"
        )
    values = []
    for name, p in zip(names, parts, strict=True):
        try:
            v = float(p)
        except ValueError:
            raise ValueError(f"{option} {text}: {name} is not a number: {p!r}") from None
        if not math.isfinite(v):
            raise ValueError(f"{option} {text}: {name} must be finite, got {p}")
        values.append(v)
    return values
