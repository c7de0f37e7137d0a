"""Shared fixtures. Slow tests run only with ``-m slow``; notebooks run in smoke mode."""

from __future__ import annotations

import os

import pytest

import wolfvla  # noqa: F401  (selects headless EGL rendering before any test imports mujoco)

os.environ.setdefault("WOLFVLA_SMOKE", "1")  # inherited by the nbval kernels


SHARED_FIXTURES = {"main_job", "references"}  # built once per session, minutes each


def pytest_collection_modifyitems(config, items):
    group_for_workers(items)
    if "slow" in (config.getoption("-m") or ""):
        return
    skip = pytest.mark.skip(reason="slow: run with -m slow")
    for item in items:
        if "slow" in item.keywords:
            item.add_marker(skip)


def group_for_workers(items) -> None:
    """Groups for pytest-xdist's ``--dist loadgroup`` (the test command runs two workers),
    so that nothing built once per session is built twice: every test that reads the
    session's main job or its reference cache, with the notebooks from 06 on (they train on
    the main job's dataset; 08 reads the references 07 solved), on one worker in collection
    order; notebooks 01-05 together, in order; every other file whole on either worker, so
    that its module's fixtures are built once."""
    for item in items:
        path = item.path
        if SHARED_FIXTURES & set(getattr(item, "fixturenames", ())) or (path.suffix == ".ipynb" and path.name >= "06"):
            group = "main_job"
        elif path.suffix == ".ipynb":
            group = "notebooks"
        else:
            group = str(path.relative_to(item.config.rootpath))
        item.add_marker(pytest.mark.xdist_group(group))


@pytest.fixture(scope="session")
def robot():
    from wolfvla.robot import RobotModel

    return RobotModel.load()


@pytest.fixture(scope="session")
def small_trajectories():
    """The quick instance of every task family, solved once per session."""
    from wolfvla.ocp import make_skill, synthesize
    from wolfvla.ocp.skills import SMALL_PARAMS

    return {family: synthesize(make_skill(family, **params)) for family, params in SMALL_PARAMS.items()}


@pytest.fixture(scope="session")
def default_trajectories():
    """Every task family at its default parameters (about a minute on 2 cores)."""
    from wolfvla.ocp import SKILLS, make_skill, synthesize

    return {family: synthesize(make_skill(family)) for family in SKILLS}


@pytest.fixture(scope="session")
def references(tmp_path_factory):
    """A reference cache shared by the benchmark tests and the main job."""
    from wolfvla.task.references import ReferenceCache

    return ReferenceCache(tmp_path_factory.mktemp("references"))


@pytest.fixture(scope="session")
def main_job(tmp_path_factory, references):
    """The README's main job on the tiny preset up to WOLF-VLA evaluated, run once per
    session (the dataset, benchmark and policy tests read its outputs): (report, figures
    folder, output folder). Its last stages, the studies and the paper, run where they are
    tested (tests/reports/test_paper.py); the whole job, in one call, is a slow test
    (tests/test_main_job.py)."""
    from wolfvla.config import SMOKE_RUN, get_preset
    from wolfvla.pipeline import run_results_stages

    figures = tmp_path_factory.mktemp("figures")
    out = tmp_path_factory.mktemp("run")
    report = run_results_stages(get_preset("tiny"), figures, out, workers=2, references_dir=references.root)
    os.environ[SMOKE_RUN] = str(out)  # the notebooks' kernels, started later, train on its dataset
    return report, figures, out


@pytest.fixture(scope="session")
def tiny_dataset(main_job):
    """The tiny preset's dataset (from the main job) and its generation summary."""
    report, _, out = main_job
    return out / "dataset", report["dataset"]


@pytest.fixture(scope="session")
def tiny_vla(main_job):
    """The main job's tiny WOLF-VLA: its dataset, feature cache, training run and results."""
    report, _, out = main_job
    return {"dataset": out / "dataset", "cache": out / "cache", "run": out / "vla",
            "eval": out / "eval" / "wolfvla", "report": report["benchmark"]["wolfvla"]}


@pytest.fixture(scope="session")
def one_squat(tmp_path_factory):
    """A one-episode dataset (one squat plan of horizon S, its nominal rollout, about 15 s)
    and the trajectory its episode was executed from (staged): read by the dataset's
    reference tests and the DAgger tests, which must leave it as it is."""
    from wolfvla.generate import DatasetConfig, generate, staging_for
    from wolfvla.trajectory import Trajectory

    config = DatasetConfig(families=("squat",), plans_per_family=1, perturbed_per_plan=0, horizon="S",
                           repo_id="wolfvla/one-squat")
    root = tmp_path_factory.mktemp("refs") / "dataset"
    summary = generate(config, root, workers=1, keep_staging=True, progress=False)
    assert summary["episodes"] == 1
    return root, Trajectory.load(staging_for(root) / "trajectories" / "squat-000000.npz")
