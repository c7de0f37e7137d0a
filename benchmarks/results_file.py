"""Where a benchmark script leaves its table: ``benchmarks/results/<name>.md``, headed
with the date, the command that made it and how loaded the machine was, so that every
figure the README gives names a file, and that file names its command.

A script collects its lines through ``Results.line`` (printed as they come) and writes
them once at the end; an interrupted run leaves the previous file as it was.
"""

from __future__ import annotations

import datetime
import os
import platform
import shlex
import sys
from pathlib import Path

RESULTS = Path(__file__).resolve().parent / "results"


def command_line() -> str:
    """The command as it was run from the repository root (thread and nice settings included)."""
    script = Path(sys.argv[0]).resolve()
    try:
        script = script.relative_to(RESULTS.parents[1])
    except ValueError:
        pass
    prefix = [f"OMP_NUM_THREADS={os.environ['OMP_NUM_THREADS']}"] if "OMP_NUM_THREADS" in os.environ else []
    if os.nice(0):
        prefix.append(f"nice -n {os.nice(0)}")
    return " ".join(prefix + [".venv/bin/python", shlex.join([str(script), *sys.argv[1:]])])


def _load() -> str:
    one, five, _ = os.getloadavg()
    return f"load average {one:.1f} (1 min), {five:.1f} (5 min) on {os.cpu_count()} cores"


class Results:
    """The lines of one benchmark run, written to ``benchmarks/results/<name>.md``."""

    def __init__(self, name: str, title: str, timed: bool = True):
        """``timed``: the figures are timings (the header then says what the load does to them)."""
        self.path = RESULTS / f"{name}.md"
        self.title, self.timed = title, timed
        self.started = datetime.datetime.now()
        self.load_at_start = _load()
        self.lines: list[str] = []

    def line(self, text: str = "") -> None:
        print(text, flush=True)
        self.lines.append(text)

    def write(self, notes: str = "") -> Path:
        """The file: title, when, where and how loaded, the command, the lines as printed."""
        header = [f"# {self.title}", "",
                  f"Made {self.started:%Y-%m-%d %H:%M} on {platform.node() or 'this machine'} "
                  f"({platform.machine()}, Python {platform.python_version()}); {self.load_at_start} at the start, "
                  f"{_load()} at the end" + (" (other work on the machine slows absolute figures; the ratios "
                                              "are measured in the same run)." if self.timed else "."), "",
                  f"Command: `{command_line()}`", ""]
        body = ["```", *self.lines, "```"]
        RESULTS.mkdir(exist_ok=True)
        self.path.write_text("\n".join(header + body + ([""] + [notes] if notes else []) + [""]))
        print(f"written: {self.path.relative_to(RESULTS.parents[1])}")
        return self.path
