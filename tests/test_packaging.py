"""environment.yml (conda) lists the same packages and versions as pyproject.toml."""

from __future__ import annotations

import re
import subprocess
import sys
import tomllib
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
CONDA_NAMES = {"pin": "pinocchio", "crocoddyl": "crocoddyl"}  # pip name -> conda-forge name


def _split(requirement: str) -> tuple[str, str]:
    name, spec = re.match(r"^([A-Za-z0-9_.\-]+(?:\[[^\]]+\])?)\s*(.*)$", requirement.strip()).groups()
    return name.lower(), spec.replace(" ", "")


def test_environment_yml_matches_pyproject():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    env = yaml.safe_load((ROOT / "environment.yml").read_text())
    conda = {}
    pip = {}
    for dep in env["dependencies"]:
        if isinstance(dep, dict):
            pip.update(_split(r) for r in dep["pip"])
        else:
            name, _, version = dep.partition("=")
            conda[name] = version
    wanted = dict(_split(r) for r in project["dependencies"] + project["optional-dependencies"]["dev"])
    for pip_name, conda_name in CONDA_NAMES.items():
        assert "==" + conda.pop(conda_name) == wanted.pop(pip_name), pip_name
    assert pip == wanted
    major, minor = re.search(r">=(\d+)\.(\d+)", project["requires-python"]).groups()
    assert conda["python"] == f"{major}.{minor}"


def test_running_python_is_the_pinned_one():
    assert sys.version_info[:2] == (3, 12)


def test_cli_lists_subcommands():
    out = subprocess.run([sys.executable, "-m", "wolfvla.cli", "--help"], capture_output=True,
                         text=True, check=True).stdout
    for command in ("run", "robot"):
        assert re.search(rf"^\s+{command}\s", out, re.M), command
