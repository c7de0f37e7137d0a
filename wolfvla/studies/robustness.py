"""The robustness table: each policy on the same episodes, without and with pushes.

    wolfvla robustness --preset small [--policies expert clone clone_nominal_only wolfvla=RUN]

The paper claims that the policy recovers from perturbations; this measures it. Every
policy runs the same part of the protocol twice, once as it is and once with seeded
pushes on the torso (``wolfvla.task.pushes``), into ``<out>/<policy>/nominal`` and
``<out>/<policy>/push``; both resume like any evaluation. The expert is the OC feedback
controller on the episode's reference (its Riccati gains), the bar every learned policy
is read against.
"""

from __future__ import annotations

from pathlib import Path

from wolfvla.results_layout import RunsLayout

DEFAULT_POLICIES = ("expert", "clone", "clone_nominal_only", "wolfvla")
SETTINGS = ("nominal", "push")


def parse_policy(entry: str, layout: RunsLayout) -> tuple[str, Path | None]:
    """``name`` or ``name=PATH``: where the trained policy is (the main job's by default)."""
    name, _, path = entry.partition("=")
    if path:
        return name, Path(path)
    defaults = {"clone": layout.eval("clone") / "clone.pt",
                "clone_nominal_only": layout.eval("clone_nominal_only") / "clone.pt", "wolfvla": layout.vla}
    if name == "expert":
        return name, None
    if name not in defaults:
        raise ValueError(f"policy {name!r}: give its checkpoint as {name}=PATH (known by default: "
                         f"expert, {', '.join(defaults)})")
    return name, defaults[name]


def load_policy(name: str, path: Path | None, threads: int | None):
    """The expert, a clone (``clone.pt``) or a LeRobot checkpoint, named ``name``."""
    from wolfvla.benchmark.policies import make_policy

    if path is None:
        return make_policy("expert")
    if not path.exists():
        raise ValueError(f"{name}: {path} does not exist (run the main job, or give {name}=PATH)")
    policy = (make_policy("clone", checkpoint=str(path)) if path.suffix == ".pt"
              else make_policy(str(path), threads=threads))
    policy.name = name
    return policy


def run_robustness(entries, benchmark, push, out: Path | str, layout: RunsLayout, dataset: Path | str | None = None,
                   references_dir=None, workers: int = 1, progress: bool = True) -> dict[str, dict[str, dict]]:
    """policy -> setting -> the evaluation's summary; ``benchmark`` a BenchmarkConfig
    without pushes, ``push`` the PushConfig of the pushed setting."""
    from dataclasses import replace

    from wolfvla.benchmark.protocol import evaluate
    from wolfvla.benchmark.unseen import dataset_parameters
    from wolfvla.reports.evaluation_tables import write_evaluation_tables
    from wolfvla.task.references import DEFAULT_DIR

    if push.count < 1:
        raise ValueError("the pushed setting needs at least one push per episode")
    chosen = [parse_policy(e, layout) for e in entries]
    policies = [load_policy(name, path, 1 if workers > 1 else None) for name, path in chosen]  # all found first
    training = dataset_parameters(dataset) if dataset else None
    results: dict[str, dict[str, dict]] = {}
    for policy in policies:
        for setting, config in (("nominal", benchmark), ("push", replace(benchmark, push=push))):
            folder = Path(out) / policy.name / setting
            results.setdefault(policy.name, {})[setting] = evaluate(
                policy, config, folder, references_dir or DEFAULT_DIR, progress=progress, workers=workers,
                training=training)
            write_evaluation_tables(folder)
    return results


def write_robustness_tables(out: Path | str, push) -> list[Path]:
    """robustness.md/.tex and safety.md/.tex (the unpushed episodes) of every policy whose
    two settings are under ``out`` with this ``push``: those of this run and of earlier ones."""
    import json
    from dataclasses import asdict

    from wolfvla.files import write_text_atomically
    from wolfvla.reports.paper import read_aggregate, read_episodes
    from wolfvla.reports.tables import robustness_table, safety_table

    out = Path(out)
    folders = sorted((p for p in out.iterdir() if p.is_dir()),
                     key=lambda p: (DEFAULT_POLICIES.index(p.name) if p.name in DEFAULT_POLICIES else 99, p.name))
    found = {p.name: {s: read_aggregate(p / s) for s in SETTINGS} for p in folders}
    found = {p: tables for p, tables in found.items() if all(t is not None for t in tables.values())
             and json.loads((out / p / "push" / "protocol.json").read_text())["protocol"]["push"] == asdict(push)}
    tables = {"robustness": robustness_table(found, push.to_dict()),
              "safety": safety_table({p: read_episodes(out / p / "nominal") for p in found})}
    written = []
    for name, (markdown, latex) in tables.items():
        write_text_atomically(out / f"{name}.md", markdown + "\n")
        write_text_atomically(out / f"{name}.tex", latex + "\n")
        written.append(out / f"{name}.md")
    return written
