"""The library's one exception family; only the CLI turns these into messages and exit codes."""

from __future__ import annotations

import re


class FtsError(Exception):
    """Base of every error the library raises on purpose.

    ``key`` names the offending case key, option or path where the raiser knows it (the CLI's
    ``--json`` error object carries it); without it, ``error_key`` reads it from the message.
    """

    def __init__(self, message: str = "", key: str | None = None) -> None:
        super().__init__(message)
        self.key = key


class CaseError(FtsError, ValueError):
    """A case file, preset or override is malformed or out of range (exit code 2 in the CLI)."""


class ConfigurationError(FtsError, ValueError):
    """A robot configuration the computation cannot use: out of reach, or a singular Jacobian."""


class ResourceError(CaseError):
    """An input that would need more memory or time than the stated limits allow."""


class OutputError(FtsError):
    """An output path that cannot be written safely (a directory, read-only, a full disk)."""


_KEY_PATTERNS = (
    re.compile(r"case key '([^']+)'"),
    re.compile(r"case keys '([^']+)'"),
    re.compile(r"unknown key '([^']+)'"),
    re.compile(r"key '([a-z_]+\.[^']+)'"),
    re.compile(r"section \[([^\]]+)\]"),
    re.compile(r"^(--[a-z-]+)"),
    re.compile(r"^case '([^']*)'"),
    re.compile(r"^case file '([^']*)'"),
)


def error_key(error: BaseException) -> str | None:
    """The case key, option or path an error is about: its ``key``, else the first one its
    message names (``case key 'robot.mass'``, ``--grid ...``), else None."""
    key = getattr(error, "key", None)
    if key:
        return key
    message = str(error)
    for pattern in _KEY_PATTERNS:
        match = pattern.search(message)
        if match:
            return match.group(1)
    return None


def shown(value, limit: int = 60) -> str:
    """``repr(value)`` cut to ``limit`` characters, for messages about hostile values."""
    try:
        text = repr(value)
    except ValueError:  # an int past Python's digit limit
        text = f"<a whole number of more than {limit} digits>"
    return clip(text, limit)


def given(value: float) -> str:
    """A number as the user gave it: ``:g`` where that is exact (1e-308, -1, 0.5), else every
    digit (1.0000001, not 1), so that a message never contradicts itself."""
    text = f"{value:g}"
    try:
        return text if float(text) == value else repr(float(value))
    except (OverflowError, ValueError):
        return text


def clip(text: str, limit: int = 80) -> str:
    """``text`` cut to ``limit`` characters, for messages that quote user input."""
    text = str(text)
    return text if len(text) <= limit else f"{text[:limit - 20]}...({len(text)} characters)"


def finite_numerics(run):
    """``run()``, with a numerical breakdown (a singular or non-finite matrix) as a
    ConfigurationError (exit 2 in the CLI; a sweep point where nothing passes):
    the schema keeps every number within 1e-12 to 1e12, but their combinations can still
    overflow the loop's matrices."""
    import numpy as np  # not at the top: the CLI imports errors before it limits BLAS threads

    try:
        return run()
    except FtsError:
        raise
    except (np.linalg.LinAlgError, FloatingPointError, OverflowError, ZeroDivisionError,
            ValueError) as err:
        if isinstance(err, ValueError) and not _non_finite(str(err)):
            raise
        raise ConfigurationError(
            f"the case's closed loop cannot be computed: a matrix is singular or not finite "
            f"({type(err).__name__}: {err}); expected gains, masses and lengths of magnitudes "
            "that work together (see docs/guide/ci.md, Limits)") from None


def _non_finite(message: str) -> bool:
    return "inf" in message.lower() or "nan" in message.lower()
