"""Checks the commands share. Each raises UsageError with the one line the user sees
(exit status 2), before any work starts and before any file is written."""

from __future__ import annotations

import json
from contextlib import contextmanager
from pathlib import Path


class UsageError(Exception):
    """Bad input from the user: reported in one line, exit status 2."""


@contextmanager
def reported_as_usage(*errors: type[Exception], prefix: str = ""):
    """A domain check's ValueError (or ``errors``) becomes the command's one-line usage error."""
    caught = errors or (ValueError,)
    try:
        yield
    except caught as exc:
        raise UsageError(f"{prefix}{exc}") from None


def at_least_one(flag: str, value: int | None, say_value: bool = False) -> None:
    """``--workers``, ``--steps``...: a count given on the command line must be 1 or more."""
    if value is not None and value < 1:
        raise UsageError(f"{flag} must be at least 1" + (f", got {value}" if say_value else ""))


def positive(flag: str, value: float | None) -> None:
    if value is not None and value <= 0:
        raise UsageError(f"{flag} must be positive")


def require_dataset(path: Path | str, flag: str | None = "--dataset", hint: str = "") -> Path:
    """A LeRobot dataset folder (it has ``meta/info.json``)."""
    path = Path(path)
    if not (path / "meta" / "info.json").exists():
        raise UsageError(f"{f'{flag} ' if flag else ''}{path} is not a dataset (no meta/info.json){hint}")
    return path


def require_out_folder(out: Path | str) -> Path:
    """``--out`` may be missing or a folder, never an existing file."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise UsageError(f"--out {out} exists and is not a folder")
    return out


def require_writable_out(out: Path | str) -> Path:
    """``--out`` a folder that can be created and written here (probed, nothing left)."""
    from wolfvla.generate import check_writable

    out = require_out_folder(out)
    with reported_as_usage(prefix="--out: "):
        check_writable(out)
    return out


def parse_settings(pairs: list[str]) -> dict:
    """``key=value`` pairs; values are read as JSON where they parse (numbers, true, null)."""
    out = {}
    for pair in pairs:
        key, sep, value = pair.partition("=")
        if not sep or not key:
            raise UsageError(f"--set {pair!r}: expected key=value")
        try:
            out[key] = json.loads(value)
        except json.JSONDecodeError:
            out[key] = value
        if isinstance(out[key], list):
            out[key] = tuple(out[key])
    return out
