"""The seed rule that the generator and the benchmark's unseen check share."""

from __future__ import annotations

from wolfvla.scene.seeds import derive_seed, training_task_seed


def test_seeds_are_those_every_existing_dataset_was_drawn_with():
    """A changed rule would silently change every dataset and the unseen check: the
    values are those of the rule the stored datasets were generated with."""
    assert training_task_seed(0, "walk_forward", 0, 0) == 388197733
    assert derive_seed(7, "noise", 1) == 2117664453


def test_the_generator_samples_its_slots_from_the_shared_rule():
    from wolfvla.generate import DatasetConfig, family_tasks

    config = DatasetConfig(families=("squat",), plans_per_family=3, seed=5)
    seeds = {seed for seed, _ in family_tasks(config, "squat")}
    assert seeds == {training_task_seed(5, "squat", slot, 0) for slot in range(3)}
