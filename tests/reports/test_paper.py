"""The studies and the paper on the tiny results: ``wolfvla ablate`` trains and examines
variants (a reused run trains once; a finished variant is never redone; another study's
folder is refused), ``wolfvla robustness`` runs the same episodes without and with
pushes, and ``wolfvla paper`` writes every table and figure the results allow, naming
the rest with the command that makes it."""

from __future__ import annotations

import json
import re
from dataclasses import replace

import pandas as pd
import pytest

from wolfvla.config import get_preset
from wolfvla.results_layout import RunsLayout


@pytest.fixture(scope="module")
def studied(main_job, references):
    """The main job's last stages on its results: its ablation study (the tiny preset's
    five paper variants), its robustness table and its paper, beside everything before them."""
    from wolfvla.pipeline import run_paper_stage, run_studies_stage

    _, _, out = main_job
    preset = get_preset("tiny")
    # one process: each of the study's evaluations is two episodes, and two worker processes
    # would each start and load the policy (and its encoders) for one of them (measured: a
    # fifth of the CPU time; the assertions below hold either way)
    studies = run_studies_stage(preset, out, references.root, workers=1)
    run_paper_stage(preset, out)
    return RunsLayout(out), studies


def test_the_ablation_study_trains_each_run_once_and_records_its_budget(studied, references):
    from wolfvla.studies.ablations import read_record, run_ablations

    layout, report = studied
    records = {name: read_record(layout.ablations / name) for name in report["ablations"]}
    assert set(records) == {"full", "no_spatial", "no_language", "paraphrase", "no_vision"}
    for name, record in records.items():
        assert record["finished"] and record["episodes"] == 2  # squat S, with and without distractors
        assert record["training"]["steps"] == 4 and record["training"]["budget_minutes"] is None
        episodes = [json.loads(line) for line in (layout.ablations / name / "eval" / "episodes.jsonl").open()]
        assert len(episodes) == 2 and all(e["safety"]["steps"] == e["steps"] for e in episodes)
    # the examiner of the full run trained nothing of its own
    assert not (layout.ablations / "paraphrase" / "train").exists()
    assert records["paraphrase"]["training"]["run"] == records["full"]["training"]["run"]
    # each variant was examined as its switch says
    protocols = {n: json.loads((layout.ablations / n / "eval" / "protocol.json").read_text()) for n in records}
    assert protocols["no_language"]["protocol"]["instruction"] == "empty"
    assert protocols["no_spatial"]["protocol"]["instruction"] == "stripped"
    assert protocols["paraphrase"]["protocol"]["instruction"] == "paraphrased"
    assert protocols["no_vision"]["protocol"]["image"] == "off"
    assert protocols["paraphrase"]["policy"] == "wolfvla:paraphrase"
    vision = json.loads((layout.ablations / "no_vision" / "train" / "wolfvla_train.json").read_text())
    assert vision["settings"]["image"] is False
    episodes = [json.loads(line) for line in (layout.ablations / "no_language" / "eval" / "episodes.jsonl").open()]
    assert all(e["instruction"] == "" for e in episodes)
    trained = json.loads((layout.ablations / "no_language" / "train" / "wolfvla_train.json").read_text())
    assert trained["settings"]["instruction"] == "empty"
    # finished variants are not redone; another study's settings are refused
    preset = get_preset("tiny")
    again = run_ablations(layout.dataset, layout.ablations, preset.ablations, preset.benchmark, ("full",),
                          references.root, layout.root / "cache", progress=False)
    assert again["full"] == records["full"]
    # an inference switch examines the run it reuses with its setting (K of the flow variant's
    # head: the default regresses), training that run first when it is not trained yet
    k1 = run_ablations(layout.dataset, layout.ablations, preset.ablations, preset.benchmark, ("k1",),
                       references.root, layout.root / "cache", progress=False)["k1"]
    flow = layout.ablations / "flow" / "train"
    assert not (layout.ablations / "k1" / "train").exists() and k1["training"]["run"] == str(flow)
    assert json.loads((flow / "checkpoints" / "last" / "pretrained_model" / "config.json").read_text())["head"] == "flow"
    assert json.loads((layout.ablations / "k1" / "eval" / "protocol.json").read_text())["policy"] == "wolfvla:k1"
    with pytest.raises(ValueError, match="other settings"):
        run_ablations(layout.dataset, layout.ablations, replace(preset.ablations, steps=5), preset.benchmark,
                      ("full",), references.root, layout.root / "cache", progress=False)
    assert "**WOLF-VLA**" in (layout.ablations / "table3.md").read_text()


def test_a_budget_sets_the_steps_from_a_timed_calibration(main_job, tmp_path):
    from wolfvla.studies.ablations import CALIBRATION_STEPS, VARIANTS, plan_training

    _, _, out = main_job
    ablations = replace(get_preset("tiny").ablations, budget_minutes=0.5)
    plan = plan_training(out / "dataset", VARIANTS["full"], ablations, tmp_path / "full", out / "cache", seed=0)
    assert plan["budget_minutes"] == 0.5 and plan["seconds_per_step"] > 0
    assert plan["steps"] >= CALIBRATION_STEPS and plan["steps"] % 10 == 0
    assert abs(plan["steps"] * plan["seconds_per_step"] - 30) < 10 * plan["seconds_per_step"] + 1
    assert not (tmp_path / "full" / "calibration").exists()  # the throwaway run is gone
    assert plan_training(out / "dataset", VARIANTS["full"], ablations, tmp_path / "full", out / "cache", 0) == plan


def test_robustness_runs_the_same_episodes_with_pushes(studied):
    layout, report = studied
    robust = report["robustness"]
    assert set(robust) == {"expert", "clone", "clone_nominal_only", "wolfvla"}
    for policy in robust:
        nominal, pushed = (layout.root / "robustness" / policy / s for s in ("nominal", "push"))
        a = [json.loads(line) for line in (nominal / "episodes.jsonl").open()]
        b = [json.loads(line) for line in (pushed / "episodes.jsonl").open()]
        assert sorted(r["key"] for r in a) == sorted(r["key"] for r in b) and len(a) == 2
        assert all(r["pushes"] == 0 for r in a) and all(r["pushes"] == 2 for r in b)
    assert robust["expert"]["nominal"] == 100.0


def test_paper_writes_every_table_it_has_results_for_and_names_the_rest(studied, tmp_path):
    from wolfvla.cli import main

    layout, _ = studied
    runs = tmp_path / "runs"
    runs.mkdir()
    (runs / "tiny").symlink_to(layout.root)
    out = tmp_path / "paper"
    assert main(["paper", "--preset", "tiny", "--runs", str(runs), "--out", str(out)]) == 0
    report = json.loads((out / "paper.json").read_text())
    for name in ("table1", "table2", "table3", "dataset_statistics", "robustness", "safety"):
        assert (out / f"{name}.md").stat().st_size > 0 and (out / f"{name}.tex").read_text().startswith(r"\begin")
    for figure in ("fig1_snapshots.png", "success_bars.png", "rom_wolfvla.png", "loss_curves.png"):
        assert (out / figure).stat().st_size > 10_000, figure
    missing = " ".join(m["what"] for m in report["missing"])
    assert "act" in missing and "diffusion" in missing and "scaling" in missing  # not run in the tests
    assert "Table III" not in missing and "robustness" not in missing
    assert "wolfvla ablate" not in (out / "missing.md").read_text()
    assert "benchmarks/vla_scaling.py" in (out / "missing.md").read_text()
    # ours beside the paper's, marked
    table2 = (out / "table2.md").read_text()
    assert "| wolfvla |" in table2 and "| expert |" in table2 and "ACT (published)" in table2
    table3 = (out / "table3.md").read_text()
    assert "**w/o language**" in table3 and "**Groot-N1 w.o vision (published)**" in table3
    # the expert breaks no limit; the table has a row for every evaluated policy
    safety = (out / "safety.md").read_text().splitlines()
    expert = next(line for line in safety if line.startswith("| expert |"))
    cells = [c.strip() for c in expert.strip("|").split("|")]
    assert cells[3] == cells[5] == "0"  # position and velocity violations
    assert any(line.startswith("| clone |") for line in safety) and any(line.startswith("| wolfvla |") for line in safety)
    robustness = (out / "robustness.md").read_text()
    assert "| expert | 2 | 100.0 |" in robustness and "2 x 60 N" in robustness
    # the main job wrote its own paper beside its results
    assert "**w/o vision**" in (layout.root / "paper" / "table3.md").read_text()


def _records_only(layout, into):
    """The results tree as the repository keeps it: every evaluation's records, the
    ablations' and robustness runs' records, the dataset's episode table; no dataset, no
    checkpoints, no cache."""
    import shutil

    for path in layout.root.rglob("*"):
        relative = path.relative_to(layout.root)
        keep = path.name in ("aggregate.csv", "episodes.jsonl", "summary.json", "protocol.json", "variant.json",
                             "train_log.csv", "wolfvla_train.json", "wolfvla_episodes.parquet")
        if path.is_file() and keep and relative.parts[0] not in ("paper", "cache") and "checkpoints" not in relative.parts:
            (into / relative).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy(path, into / relative)


def test_paper_from_records_alone_pools_seeds_and_gives_intervals(studied, tmp_path):
    """``wolfvla paper --results DIR`` on records alone: the tables, a policy evaluated with
    two training seeds pooled (twice the episodes, the same rates), every task's rate with
    its interval and counts; what needs the dataset itself is named missing."""
    import shutil

    from wolfvla.benchmark.results import pool_seeds
    from wolfvla.cli import main

    layout, _ = studied
    records = tmp_path / "records"
    _records_only(layout, records)
    assert not (records / "dataset" / "meta" / "info.json").exists()
    one = records / "eval" / "wolfvla"
    for seed in ("seed0", "seed1"):  # the same run as two seeds: pooling doubles n, keeps the rates
        (one / seed).mkdir()
        for name in ("aggregate.csv", "episodes.jsonl", "summary.json", "protocol.json"):
            shutil.copy(one / name, one / seed / name)
    single = pd.read_csv(one / "aggregate.csv")
    for name in ("aggregate.csv", "episodes.jsonl", "summary.json", "protocol.json"):
        (one / name).unlink()
    pool_seeds(one)
    pooled = pd.read_csv(one / "aggregate.csv")
    assert not (one / "episodes.jsonl").exists()
    assert pooled["episodes"].sum() == 2 * single["episodes"].sum()
    merged = single.merge(pooled, on=["family", "horizon", "distractors"], suffixes=("", "_pooled"))
    assert len(merged) == len(single) and (merged["success"] == merged["success_pooled"]).all()
    assert json.loads((one / "summary.json").read_text())["config"]["seeds"] == ["seed0", "seed1"]
    clone = records / "eval" / "clone"  # a policy's other seed examined beside it (vla_small.py --clone-seeds)
    assert (clone / "aggregate.csv").exists()
    shutil.copytree(clone, records / "eval" / "clone-seed1")
    clone_n = 2 * len((clone / "episodes.jsonl").read_text().splitlines())

    out = tmp_path / "paper"
    assert main(["paper", "--preset", "tiny", "--results", str(records), "--out", str(out)]) == 0
    for name in ("table1", "table2", "table2_intervals", "table3", "table3_intervals", "dataset_statistics",
                 "robustness", "safety"):
        assert (out / f"{name}.md").stat().st_size > 0, name
    intervals = (out / "table2_intervals.md").read_text()
    n = int(2 * single["episodes"].sum())
    row = next(line for line in intervals.splitlines() if line.startswith("| wolfvla |"))
    assert row.startswith(f"| wolfvla | {n} |") and f"(n={n})" in row  # the seven tasks' average
    counts = re.findall(r"\((\d+)/(\d+)\)", row)
    assert sum(int(total) for _, total in counts) == n and all(int(k) <= int(total) for k, total in counts)
    assert next(line for line in intervals.splitlines() if line.startswith("| clone |")).startswith(
        f"| clone | {clone_n} |")  # both seeds in one row, none of its own
    assert "clone-seed1" not in intervals and "clone-seed1" not in (out / "table2.md").read_text()
    assert "**w/o vision**" in (out / "table3.md").read_text()
    assert "w/o vision" in (out / "table3_intervals.md").read_text()
    missing = json.loads((out / "paper.json").read_text())["missing"]
    assert any("Fig. 1" in m["what"] for m in missing)
    # the commands that fill the gaps work in the checkout's data/runs, never in the records
    assert missing and not any(str(records) in m["command"] for m in missing)
    assert any("data/runs/tiny/dataset" in m["command"] for m in missing)
    # Fig. 1 drawn when the records were published (vla_small.py --records) comes from them
    from wolfvla.reports.dataset_figures import SNAPSHOTS

    shutil.copyfile(layout.root / "paper" / SNAPSHOTS, records / "dataset" / SNAPSHOTS)
    assert main(["paper", "--preset", "tiny", "--results", str(records), "--out", str(tmp_path / "again")]) == 0
    again = json.loads((tmp_path / "again" / "paper.json").read_text())
    assert SNAPSHOTS in again["written"] and not any("Fig. 1" in m["what"] for m in again["missing"])
    assert (tmp_path / "again" / SNAPSHOTS).read_bytes() == (records / "dataset" / SNAPSHOTS).read_bytes()


def test_paper_from_records_writes_nothing_into_them(studied, tmp_path, monkeypatch):
    """Without ``--out``, ``--results`` writes to the checkout's ``data/paper/PRESET``."""
    from wolfvla.cli import main

    layout, _ = studied
    records = tmp_path / "records"
    _records_only(layout, records)
    before = sorted(p.relative_to(records) for p in records.rglob("*"))
    checkout = tmp_path / "checkout"
    checkout.mkdir()
    (checkout / "pyproject.toml").write_text('[project]\nname = "wolfvla"\n')
    monkeypatch.chdir(checkout)
    assert main(["paper", "--results", str(records)]) == 0  # the preset read from the records
    assert sorted(p.relative_to(records) for p in records.rglob("*")) == before
    assert (checkout / "data" / "paper" / "tiny" / "table2.md").exists()


def test_pooling_refuses_seeds_examined_differently(studied, tmp_path):
    import shutil

    from wolfvla.benchmark.results import pool_seeds

    layout, _ = studied
    for seed in ("seed0", "seed1"):
        shutil.copytree(layout.eval("wolfvla"), tmp_path / "wolfvla" / seed)
    protocol = json.loads((tmp_path / "wolfvla" / "seed1" / "protocol.json").read_text())
    protocol["protocol"]["instruction"] = "empty"
    (tmp_path / "wolfvla" / "seed1" / "protocol.json").write_text(json.dumps(protocol))
    with pytest.raises(ValueError, match="another protocol"):
        pool_seeds(tmp_path / "wolfvla")
    assert not (tmp_path / "wolfvla" / "aggregate.csv").exists()
    with pytest.raises(FileNotFoundError):
        pool_seeds(tmp_path / "nothing")


def test_interval_table_counts_soft_success_on_the_stairs_and_averages_like_for_like():
    from wolfvla.reports.tables import success_intervals_table

    def record(family, success, soft=None, fell=False):
        return {"family": family, "success": success, "soft_success": soft, "fell": fell}

    records = {"a": [record("walk_forward", True), record("walk_forward", False, fell=True),
                     record("stairs_up", False, soft=True), record("stairs_up", False, soft=False)]}
    markdown, latex = success_intervals_table(records)
    row = markdown.splitlines()[2]
    assert row.startswith("| a | 4 | 50% [9, 91] (1/2) | 50% [9, 91] (1/2) |")  # WF, then W.CS.U by soft success
    assert row.endswith("| - | - | 1 |")  # WA and W.CS.U/D were not examined: no average
    full = {"b": [record(f, True, soft=True) for f in ("walk_forward", "walk_around", "stairs_up", "stairs_up_down")]}
    assert "| 100.0 [51, 100] (n=4) | - |" in success_intervals_table(full)[0]
    assert r"50\%" in latex


def test_paper_without_results_says_what_to_run(tmp_path):
    from wolfvla.cli import main

    assert main(["paper", "--preset", "tiny", "--runs", str(tmp_path)]) == 2
    (tmp_path / "tiny").mkdir()
    assert main(["paper", "--preset", "tiny", "--runs", str(tmp_path), "--out", str(tmp_path / "p")]) == 1
    text = (tmp_path / "p" / "missing.md").read_text()
    assert "wolfvla run --preset tiny" in text and "wolfvla ablate --preset tiny" in text


def test_published_table_iii_averages_are_the_papers():
    """The paper prints each block's average rounded; ours from the typed rows agree."""
    from wolfvla.reports.published import TABLE_III

    printed = {"Groot-N1": (99, 27, 51, 44), "Groot-N1 w.o spatial info": (99, 20, 42, 31),
               "Groot-N1 w.o language": (99, 19, 38, 32), "Groot-N1 + Instruction paraphrasing": (99, 22, 51, 42),
               "Groot-N1 w.o vision": (5, 0, 11, 11)}
    for block, averages in printed.items():
        ours = [sum(row.values()) / 6 for row in TABLE_III[block].values()]
        assert all(abs(a - b) < 1.0 for a, b in zip(ours, averages)), (block, ours)


def test_safety_and_robustness_tables_from_records():
    from wolfvla.reports.tables import robustness_table, safety_table

    def safety(pos, vel, tau, worst, energy, path):
        return {"steps": 100, "position_violations": pos, "velocity_violations": vel, "torque_violations": tau,
                "position_worst_ratio": worst, "velocity_worst_ratio": worst, "torque_worst_ratio": worst,
                "energy_j": energy, "path_m": path, "energy_per_m": energy / path if path >= 0.25 else None}

    records = {"expert": [{"safety": safety(0, 0, 0, 0.8, 200.0, 1.0)}, {"safety": safety(0, 0, 0, 0.5, 10.0, 0.0)}],
               "policy": [{"safety": safety(3, 1, 7, 1.4, 600.0, 1.0)}, {}]}
    markdown, latex = safety_table(records)
    rows = {line.split("|")[1].strip(): [c.strip() for c in line.strip("|").split("|")] for line in markdown.splitlines()[2:]}
    assert rows["expert"] == ["expert", "2", "200", "0", "0.80", "0", "0.80", "0", "0.80", "200.0", "1.00"]
    assert rows["policy"] == ["policy", "1", "100", "3", "1.40", "1", "1.40", "7", "1.40", "600.0", "3.00"]
    assert r"\begin{tabular}" in latex
    table = pd.DataFrame([{"family": "squat", "horizon": "S", "distractors": False, "episodes": 4, "success": 75.0,
                           "fell": 0.0}])
    pushed = table.assign(success=25.0, fell=50.0)
    markdown, _ = robustness_table({"clone": {"nominal": table, "push": pushed}}, {"count": 2, "force_n": 60.0})
    assert "| clone | 4 | 75.0 | 25.0 | -50.0 | 0.0 | 50.0 |" in markdown


def test_every_ablation_switch_names_a_real_setting():
    """A variant is one switch from the default: each of its keys is a field of the settings
    it changes, its value differs from the default, and a reused run exists."""
    from dataclasses import fields

    from wolfvla.benchmark.protocol import BenchmarkConfig
    from wolfvla.policy.vla.configuration_wolfvla import WolfVLAConfig
    from wolfvla.policy.vla.train import TrainSettings
    from wolfvla.studies.ablations import VARIANTS

    defaults = WolfVLAConfig()
    settings = {"train": {f.name for f in fields(TrainSettings)}, "config": {f.name for f in fields(WolfVLAConfig)},
                "inference": {f.name for f in fields(WolfVLAConfig)},
                "protocol": {f.name for f in fields(BenchmarkConfig)}}
    for variant in VARIANTS.values():
        for kind, names in settings.items():
            switch = getattr(variant, kind)
            assert set(switch) <= names, (variant.name, kind, set(switch) - names)
            if kind in ("config", "inference"):
                assert all(getattr(defaults, k) != v for k, v in switch.items()), variant.name
        assert variant.reuses is None or VARIANTS[variant.reuses].reuses is None, variant.name
    assert VARIANTS["fourier_numbers"].config == {"numeric_tag_frequencies": 8}
