"""The per-episode row a generated dataset keeps beside LeRobot's frames
(``meta/wolfvla_episodes.parquet``): what the episode is (family, scene, parameters,
seed, instruction), how its plan was solved and how closely the expert followed it.
Whatever asks what an episode is reads it: the statistics, the validation, the
trainings and the benchmark's unseen check."""

from __future__ import annotations

import json

from wolfvla.files import json_default


def episode_row(task, traj, seed, slot, rollout, noise, episode, nominal, text) -> dict:
    """The row of one rollout (``rollout`` 0: the nominal one, whose report is ``nominal``)."""
    scene, p = task.scene, task.params
    return {
        "plan_id": traj.id, "family": task.family, "slot": slot, "seed": seed, "split": scene.split,
        "target_type": scene.target.type, "target_colour": scene.target.colour,
        "target_x": scene.target.x, "target_y": scene.target.y, "grid_i": scene.grid_cell[0],
        "grid_j": scene.grid_cell[1], "n_distractors": len(scene.distractors),
        "distractors": json.dumps([d.to_dict() for d in scene.distractors]),
        "horizon": task.horizon, "params": json.dumps(p, sort_keys=True),
        "stair_rise": p.get("rise", float("nan")), "stair_tread": p.get("tread", float("nan")),
        "squat_height": p.get("height", float("nan")),
        "ocp_iterations": traj.solver["iterations"], "ocp_solve_s": traj.report["solve_s"],
        "ocp_warm_started": traj.report["warm_started"], "ocp_cost": traj.solver["cost"],
        "expert_max_base_error_m": nominal["max_base_error_m"],
        "expert_final_error_m": nominal["final_target_error_m"],
        "rollout": "nominal" if rollout == 0 else "perturbed", "rollout_index": rollout, "noise_std": noise,
        "episode_max_base_error_m": episode.report["max_base_error_m"],
        "instruction": text["instruction"], "instruction_template": text["template"],
        "instruction_paraphrased": text["paraphrased"],
        "frames": episode.frames, "length_s": episode.frames * traj.dt,
        "scene": json.dumps(scene.to_dict(), default=json_default),
    }
