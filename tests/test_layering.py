"""The data flow is one way: the exam room and the environment never import the
examiner (wolfvla.benchmark), the dataset format never solves OCPs, a policy never
imports how it is scored, and the examiner never imports the reports.

Two checks: which modules importing a module loads (``sys.modules`` in a fresh
process), and which modules its source can reach through any import statement, those
inside functions included (an import that only runs when a function is called loads
nothing at import time, yet is the same dependency)."""

from __future__ import annotations

import ast
import subprocess
import sys
from functools import lru_cache
from pathlib import Path

import pytest

import wolfvla

SOURCE_ROOT = Path(wolfvla.__file__).resolve().parents[1]  # the folder holding wolfvla/

RULES = [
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
]
# the benchmark's examiner and scoring (its policy interface, policies and lerobot_policy, is not)
EXAMINER = tuple(f"wolfvla.benchmark.{m}" for m in ("protocol", "metrics", "results", "selection",
                                                    "unseen"))
# read by their sources only (loading them in a fresh process would add nothing: their
# dependencies on the layers above would all sit inside functions)
SOURCE_RULES = [
    ("wolfvla.benchmark.unseen", ("wolfvla.generate",)),  # the seed rule is the scene layer's
    ("wolfvla.scene.seeds", ("wolfvla.generate", "wolfvla.benchmark")),
] + [  # DAgger's rollouts see the learner through the policy interface only, never the examiner
    (f"wolfvla.dagger.{path.stem}", EXAMINER + ("wolfvla.env.wolfvla_env", "wolfvla.studies", "wolfvla.reports",
                                                "wolfvla.cli"))
    for path in sorted((SOURCE_ROOT / "wolfvla" / "dagger").glob("[a-z]*.py"))
] + [  # the examiner writes its records; the reports, studies and commands read them
    (f"wolfvla.benchmark.{path.stem}", ("wolfvla.reports", "wolfvla.studies", "wolfvla.pipeline", "wolfvla.cli"))
    for path in sorted((SOURCE_ROOT / "wolfvla" / "benchmark").glob("[a-z]*.py"))
]


def _imported_after(module: str) -> set[str]:
    code = f"import sys, {module}; print('\\n'.join(m for m in sys.modules if m.startswith('wolfvla')))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    return set(out.split())


@pytest.mark.parametrize("module,forbidden", RULES)
def test_lower_layers_do_not_import_upper_ones(module, forbidden):
    """(``import wolfvla`` registers the gymnasium ids: ``wolfvla.env.registration``
    alone, which imports nothing of the environment.)"""
    loaded = _imported_after(module)
    assert not [m for m in loaded if m.startswith(forbidden)], sorted(m for m in loaded if m.startswith(forbidden))


# -- the same rules read from the sources ---------------------------------------------------------
def _module_file(name: str, root: Path) -> Path | None:
    base = root.joinpath(*name.split("."))
    return next((p for p in (base.with_suffix(".py"), base / "__init__.py") if p.is_file()), None)


@lru_cache(maxsize=None)
def _imports(name: str, root: Path, whole: bool) -> frozenset[tuple[str, bool]]:
    """The wolfvla modules the module's source imports, each with whether it runs whole:
    a module an import names may have any of its functions called; a parent package
    that only runs on the way to its submodule runs its top level alone (a lazy
    ``__getattr__`` re-export imports only when its name is asked for, by an import
    that names the package). ``whole``: every statement, else the top level only."""
    path = _module_file(name, root)
    if path is None:  # a namespace folder: nothing of its own runs
        return frozenset()
    tree = ast.parse(path.read_text())
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    named = set()
    for node in ast.walk(tree) if whole else tree.body:
        if isinstance(node, ast.Import):
            named |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom):
            parts = package.split(".")
            base = ".".join(parts[:len(parts) - node.level + 1] + [node.module or ""]).strip(".") \
                if node.level else node.module
            submodules = {f"{base}.{a.name}" for a in node.names if _module_file(f"{base}.{a.name}", root)}
            named |= submodules | ({base} if len(submodules) < len(node.names) else set())
    found = set()
    for module in (m for m in named if m == "wolfvla" or m.startswith("wolfvla.")):
        parts = module.split(".")
        found |= {(".".join(parts[:k]), False) for k in range(1, len(parts))} | {(module, True)}
    return frozenset(found)


def reachable(module: str, root: Path = SOURCE_ROOT) -> dict[str, str]:
    """Every module the source of ``module`` can reach through import statements,
    function-level ones included, each with the module that imports it (``""``: itself)."""
    parts = module.split(".")
    todo = [(module, True, "")] + [(".".join(parts[:k]), False, module) for k in range(1, len(parts))]
    seen: set[tuple[str, bool]] = set()
    via: dict[str, str] = {}
    while todo:
        name, whole, importer = todo.pop()
        if (name, whole) in seen or (name, True) in seen:
            continue
        seen.add((name, whole))
        via.setdefault(name, importer)
        todo += [(m, w, name) for m, w in _imports(name, root, whole) if (m, w) not in seen]
    return via


def upward_imports(module: str, forbidden: tuple[str, ...], root: Path = SOURCE_ROOT) -> list[str]:
    """The forbidden modules ``module`` reaches, each as its import chain."""
    via = reachable(module, root)

    def chain(name):
        links = [name]
        while via.get(links[-1]):
            links.append(via[links[-1]])
        return " <- ".join(links)

    return sorted(chain(m) for m in via if m.startswith(forbidden))


@pytest.mark.parametrize("module,forbidden", RULES + SOURCE_RULES)
def test_no_upward_import_even_inside_a_function(module, forbidden):
    assert upward_imports(module, forbidden) == []


def test_the_source_check_sees_an_import_planted_inside_a_function(tmp_path):
    """The runtime check cannot see it (the function never runs); the source check must."""
    for name, text in {"wolfvla/__init__.py": "", "wolfvla/benchmark/__init__.py": "",
                       "wolfvla/benchmark/protocol.py": "def evaluate(): pass\n",
                       "wolfvla/task/__init__.py": "", "wolfvla/task/goal.py": "GOAL = 0.15\n",
                       "wolfvla/task/success.py": "from wolfvla.task.goal import GOAL\n\n\ndef solved():\n"
                                                  "    return GOAL\n"}.items():
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_text(text)
    assert upward_imports("wolfvla.task.success", ("wolfvla.benchmark",), tmp_path) == []
    (tmp_path / "wolfvla/task/goal.py").write_text("GOAL = 0.15\n\n\ndef score():\n"
                                                   "    from ..benchmark import protocol\n\n"
                                                   "    return protocol.evaluate()\n")
    _imports.cache_clear()
    assert upward_imports("wolfvla.task.success", ("wolfvla.benchmark",), tmp_path) == [
        "wolfvla.benchmark <- wolfvla.task.goal <- wolfvla.task.success",
        "wolfvla.benchmark.protocol <- wolfvla.task.goal <- wolfvla.task.success"]


def _private_imports_across_packages(root: Path = SOURCE_ROOT) -> list[str]:
    found = []
    for path in sorted((root / "wolfvla").rglob("*.py")):
        here = path.relative_to(root).parts[:2]  # wolfvla/<package or module>
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.level == 0 and (node.module or "").startswith("wolfvla."):
                there = tuple(node.module.split(".")[:2])
                found += [f"{path.relative_to(root)}: {node.module}.{a.name}" for a in node.names
                          if a.name.startswith("_") and there != (here[0], here[1].removesuffix(".py"))]
    return found


def test_no_module_imports_another_packages_private_names():
    """A private name is a package's own rule (as the generator's ``_seed`` was): one
    that others need moves to where both can read it, under a public name."""
    assert _private_imports_across_packages() == []


def test_import_wolfvla_stays_light():
    """Registering the environments must not load the engines."""
    code = "import sys, wolfvla; print(sorted(m for m in ('mujoco', 'pinocchio', 'torch') if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"
