"""One rule for where results live: every command and notebook reads and writes
``data/runs`` of the checkout it works in, found from the working directory upwards."""

from __future__ import annotations

from pathlib import Path

import wolfvla
from wolfvla.cli import main
from wolfvla.results_layout import RunsLayout, default_runs_dir, project_root


def _checkout(folder: Path, name: str = "wolfvla") -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "pyproject.toml").write_text(f'[project]\nname = "{name}"\nversion = "0"\n')
    return folder


def test_the_checkout_is_found_from_a_folder_inside_it(tmp_path):
    clone = _checkout(tmp_path / "clone")
    notebooks = clone / "notebooks" / "deeper"
    notebooks.mkdir(parents=True)
    assert project_root(notebooks) == clone.resolve()
    _checkout(clone / "vendor" / "other", name="other")  # another project's pyproject is passed over
    assert project_root(clone / "vendor" / "other") == clone.resolve()


def test_outside_any_checkout_the_package_checkout_is_used(tmp_path):
    outside = tmp_path / "elsewhere"
    outside.mkdir()
    assert not any((p / "pyproject.toml").exists() for p in (outside, *outside.parents))
    assert project_root(outside) == Path(wolfvla.__file__).resolve().parents[1]


def test_commands_and_layouts_read_the_checkout_they_run_in(tmp_path, monkeypatch, capsys):
    clone = _checkout(tmp_path / "clone")
    (clone / "notebooks").mkdir()
    monkeypatch.chdir(clone / "notebooks")
    assert default_runs_dir() == clone.resolve() / "data" / "runs"
    assert RunsLayout.for_preset("tiny").root == clone.resolve() / "data" / "runs" / "tiny"
    assert main(["paper", "--preset", "tiny"]) == 2
    assert str(clone.resolve() / "data" / "runs" / "tiny") in capsys.readouterr().err
    (clone / "data" / "runs" / "tiny").mkdir(parents=True)
    (clone / "data" / "runs" / "tiny" / "paper").write_text("a file")
    assert main(["paper", "--preset", "tiny"]) == 2  # found the folder: now its --out is refused
    assert "not a folder" in capsys.readouterr().err
