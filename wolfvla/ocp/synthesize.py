"""Skill -> phase plan -> Box-FDDP -> checked Trajectory: the one call the pipeline uses."""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from wolfvla.ocp.builder import ProblemBuilder
from wolfvla.ocp.feasibility import Tolerances, check
from wolfvla.ocp.phases import FEET, CoMMove, Step
from wolfvla.ocp.skills import Gait, Skill
from wolfvla.ocp.solve import Solution, SolverConfig, solve_plan
from wolfvla.robot.model import RobotModel
from wolfvla.robot.state import yaw_of
from wolfvla.trajectory import Trajectory


@lru_cache(maxsize=1)
def ocp_fingerprint() -> str:
    """A digest of everything that shapes a solution (the OCP and robot code, the model
    file): caches of solved motions key on it, so a changed weight or phase design
    never serves a motion solved under the old one. The code counts as what it does: its
    docstrings, comments and layout are left out, so a corrected sentence keeps the
    solved references and a resumable generation valid."""
    import hashlib
    from pathlib import Path

    from wolfvla.robot import rh5_constants as rh5

    package = Path(__file__).resolve().parents[1]
    files = sorted([*(package / "ocp").glob("*.py"), *(package / "robot").glob("*.py"),
                    package / "trajectory.py", rh5.MODEL_XML])
    digest = hashlib.sha1()
    for path in files:
        digest.update(path.name.encode())
        digest.update(code_without_prose(path.read_text()).encode() if path.suffix == ".py" else path.read_bytes())
    return digest.hexdigest()[:12]


def code_without_prose(source: str) -> str:
    """Python source as it runs: parsed (comments and layout go) with every module, class
    and function docstring removed, printed back."""
    import ast

    tree = ast.parse(source)
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)) and node.body \
                and isinstance(node.body[0], ast.Expr) and isinstance(node.body[0].value, ast.Constant) \
                and isinstance(node.body[0].value.value, str):
            node.body = node.body[1:] or [ast.Pass()]
    return ast.unparse(tree)


@lru_cache(maxsize=4)
def default_builder() -> ProblemBuilder:
    return ProblemBuilder(RobotModel.load())


def synthesize(skill: Skill, builder: ProblemBuilder | None = None, seed: int = 0, gait: Gait = Gait(),
               solver: SolverConfig = SolverConfig(), tolerances: Tolerances = Tolerances(),
               warm_start: Trajectory | None = None) -> Trajectory:
    """Solve one motion. ``warm_start``: a solved neighbour with the same knots (its states
    and torques start the solver instead of the kinematic guess)."""
    builder = builder or default_builder()
    phases, terrain = skill.plan(gait)
    x0 = builder.x_standing.copy()
    plan = builder.build(x0, phases)
    guess = _as_solver_guess(warm_start, plan, phases) if warm_start is not None else None
    solution = solve_plan(builder, x0, plan, solver, warm_start=guess)
    traj = to_trajectory(builder, solution, skill, seed, terrain)
    report = check(builder.robot, traj.q, traj.v, traj.tau, traj.contacts, traj.forces, plan.final_feet,
                   plan.final_com, terrain, solution.converged, solution.feasible, solution.iterations,
                   tolerances, com_height_checkpoints=_com_checkpoints(phases, plan))
    traj.report = {"family": skill.family, **report.to_dict(), "solve_s": round(solution.solve_s, 4),
                   "motion_s": round(traj.duration_s, 4),
                   "warm_started": guess is not None}
    traj.footsteps = [
        {"swing": p.swing, "x": float(p.target.x), "y": float(p.target.y), "z": float(p.target.z),
         "yaw": float(p.target.yaw), "knots": p.knots} for p in phases if isinstance(p, Step)
    ]
    return traj


def to_trajectory(builder: ProblemBuilder, solution: Solution, skill: Skill, seed: int, terrain) -> Trajectory:
    """Fold the touchdown knots (no duration) into uniform 30 ms knots."""
    nq = builder.model.nq
    running = [i for i, k in enumerate(solution.knots) if k.kind == "running"]
    states = [solution.xs[i] for i in running] + [solution.xs[-1]]
    q = np.array([x[:nq] for x in states])
    v = np.array([x[nq:] for x in states])
    tau = np.array([solution.us[i] for i in running])
    gains = np.array([solution.K[i] for i in running])
    contacts = np.zeros((len(states), 2), dtype=bool)
    feet_ref = np.zeros((len(states), 2, 4))
    forces = np.zeros((len(running), 2, 6))
    com_ref = np.zeros((len(running), 3))
    for row, i in enumerate(running):
        knot = solution.knots[i]
        for j, foot in enumerate(FEET):
            contacts[row, j] = foot in knot.contacts
            pose = knot.feet[foot]
            feet_ref[row, j] = (pose.x, pose.y, pose.z, pose.yaw)
            if knot.swing == foot and knot.swing_ref is not None:
                ref = knot.swing_ref
                feet_ref[row, j] = (*ref.translation, yaw_of(ref.rotation))
            if foot in solution.forces[i]:
                forces[row, j] = solution.forces[i][foot]
        com_ref[row] = knot.com_target
    contacts[-1] = True
    last = solution.knots[-1].feet
    for j, foot in enumerate(FEET):
        feet_ref[-1, j] = (last[foot].x, last[foot].y, last[foot].z, last[foot].yaw)
    dt = builder.config.dt
    return Trajectory(
        family=skill.family, params=skill.params(), seed=seed, dt=dt, t=np.arange(len(states)) * dt,
        q=q, v=v, tau=tau, K=gains, contacts=contacts, feet_ref=feet_ref, com_ref=com_ref, forces=forces,
        terrain=terrain.to_dict(), cost_terms={k: round(float(v_), 6) for k, v_ in solution.term_costs.items()},
        solver={"converged": solution.converged, "feasible": solution.feasible,
                "iterations": solution.iterations, "stop": solution.stop, "cost": solution.cost,
                "solve_s": solution.solve_s, "history": solution.history},
    )


def _com_checkpoints(phases, plan) -> list[tuple[int, float]]:
    """(state index, CoM height) at the end of every CoM move: the state after its last knot."""
    out, row = [], 0
    last_row = {}
    for knot in plan.knots:
        if knot.kind == "running":
            row += 1
            last_row[knot.phase] = row
    for index, phase in enumerate(phases):
        if isinstance(phase, CoMMove) and index in last_row:
            out.append((last_row[index], plan.knots[0].feet["left"].z + phase.com_height))
    return out


def footstep_signature(phases) -> list[tuple]:
    return [(p.swing, p.knots) for p in phases if isinstance(p, Step)]


def compatible(neighbour: Trajectory, phases, tolerance_m: float = 0.25, tolerance_rad: float = 0.3) -> bool:
    """A neighbour can warm-start a plan when its steps are the same (swing feet and
    knots) and land within ``tolerance`` of the plan's footsteps."""
    steps = [p for p in phases if isinstance(p, Step)]
    if [(s["swing"], s["knots"]) for s in neighbour.footsteps] != footstep_signature(phases):
        return False
    for old, new in zip(neighbour.footsteps, steps):
        if (np.hypot(old["x"] - new.target.x, old["y"] - new.target.y) > tolerance_m
                or abs(old["z"] - new.target.z) > 0.05 or abs(old["yaw"] - new.target.yaw) > tolerance_rad):
            return False
    return True


def _as_solver_guess(neighbour: Trajectory, plan, phases) -> tuple[list, list] | None:
    """The neighbour's states and torques on the plan's knots, touchdowns re-inserted;
    None when the neighbour is not close enough (see ``compatible``)."""
    kinds = [k.kind for k in plan.knots]
    if sum(1 for k in kinds if k == "running") != neighbour.knots or not compatible(neighbour, phases):
        return None
    xs, us, row = [], [], 0
    for kind in kinds:
        x = np.r_[neighbour.q[row], neighbour.v[row]]
        if kind == "running":
            xs.append(x)
            us.append(neighbour.tau[row])
            row += 1
        else:
            xs.append(x)
            us.append(np.zeros(0))
    xs.append(np.r_[neighbour.q[-1], neighbour.v[-1]])
    return xs, us

