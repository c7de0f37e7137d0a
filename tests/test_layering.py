"""The data flow is one way: the exam room and the environment never import the
examiner (wolfvla.benchmark), the dataset format never solves OCPs, and a policy never
imports how it is scored."""

from __future__ import annotations

import subprocess
import sys

import pytest


def _imported_after(module: str) -> set[str]:
    code = f"import sys, {module}; print('\\n'.join(m for m in sys.modules if m.startswith('wolfvla')))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    return set(out.split())


@pytest.mark.parametrize("module,forbidden", [
    ("wolfvla.env", ("wolfvla.benchmark",)),
    ("wolfvla.task.success", ("wolfvla.benchmark", "wolfvla.env.wolfvla_env")),
    ("wolfvla.task.references", ("wolfvla.benchmark", "wolfvla.env.wolfvla_env")),
    ("wolfvla.dataset.writer", ("wolfvla.generate", "wolfvla.benchmark", "wolfvla.env.wolfvla_env")),
    ("wolfvla.policy.clone.modeling_clone", ("wolfvla.benchmark", "wolfvla.task", "wolfvla.env.wolfvla_env")),
    ("wolfvla.policy.vla.modeling_wolfvla", ("wolfvla.benchmark", "wolfvla.task", "wolfvla.env.wolfvla_env")),
    ("wolfvla.policy.vla.train", ("wolfvla.benchmark", "wolfvla.task", "wolfvla.env.wolfvla_env")),
    ("wolfvla.policy.lerobot_baselines", ("wolfvla.benchmark", "wolfvla.task", "wolfvla.env.wolfvla_env")),
    ("wolfvla.reports.tables", ("wolfvla.benchmark", "wolfvla.policy", "wolfvla.env.wolfvla_env")),
    ("wolfvla.dataset.frames", ("wolfvla.generate", "wolfvla.benchmark", "wolfvla.policy")),
    ("wolfvla.reports.paper", ("wolfvla.benchmark", "wolfvla.policy", "wolfvla.env.wolfvla_env", "wolfvla.studies")),
    ("wolfvla.sim.safety", ("wolfvla.benchmark", "wolfvla.env.wolfvla_env", "wolfvla.task")),
])
def test_lower_layers_do_not_import_upper_ones(module, forbidden):
    """(``import wolfvla`` registers the gymnasium ids: ``wolfvla.env.registration``
    alone, which imports nothing of the environment.)"""
    loaded = _imported_after(module)
    assert not [m for m in loaded if m.startswith(forbidden)], sorted(m for m in loaded if m.startswith(forbidden))


def test_import_wolfvla_stays_light():
    """Registering the environments must not load the engines."""
    code = "import sys, wolfvla; print(sorted(m for m in ('mujoco', 'pinocchio', 'torch') if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"
