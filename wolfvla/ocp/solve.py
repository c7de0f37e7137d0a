"""Box-FDDP on a plan's shooting problem, started from a kinematic or a neighbour's guess.

Box-FDDP bounds the torques (the models' ``u_lb/u_ub`` = effort limits); positions
and velocities are kept inside their limits by the barrier cost and checked
afterwards (``feasibility.py``), since the solver does not bound them.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import crocoddyl
import numpy as np

from wolfvla.ocp.builder import Knot, Plan, ProblemBuilder
from wolfvla.ocp.guess import kinematic_guess


@dataclass(frozen=True)
class SolverConfig:
    """max_iterations: Box-FDDP iterations at most.
    th_stop_per_knot: the stopping threshold on Box-FDDP's criterion (squared norm of
        the control gradient summed over knots) is this times the number of knots.
    init_reg: initial regularisation."""

    max_iterations: int = 200
    th_stop_per_knot: float = 1e-5
    init_reg: float = 1e-1

    def __post_init__(self):
        if self.max_iterations < 1 or self.th_stop_per_knot <= 0:
            raise ValueError("need max_iterations >= 1 and th_stop_per_knot > 0")


@dataclass
class Solution:
    """The solver's output on one plan."""

    converged: bool  # stopping criterion met
    feasible: bool  # dynamics gaps closed
    iterations: int
    stop: float
    cost: float
    solve_s: float
    xs: np.ndarray  # (N + 1) x nx, touchdown knots included
    us: list[np.ndarray]  # N controls (empty for touchdown knots)
    K: list[np.ndarray]  # N feedback gains (nu x ndx; empty for touchdowns)
    knots: list[Knot]
    term_costs: dict[str, float]
    forces: list[dict[str, np.ndarray]]  # per knot: foot -> world-aligned contact wrench
    history: dict[str, list[float]] = field(default_factory=dict)  # per iteration


def term_costs(problem: crocoddyl.ShootingProblem, dt: float) -> dict[str, float]:
    """Weighted cost of each named term summed over the horizon (running costs x dt)."""
    out: dict[str, float] = {}

    def add(model, data, scale):
        costs_model = model.differential.costs if hasattr(model, "differential") else model.costs
        costs_data = data.differential.costs if hasattr(data, "differential") else data.costs
        for name, item in costs_model.costs.todict().items():
            term = name.split("/")[0]
            out[term] = out.get(term, 0.0) + scale * item.weight * costs_data.costs[name].cost

    for model, data in zip(problem.runningModels, problem.runningDatas):
        add(model, data, dt if hasattr(model, "differential") else 1.0)
    add(problem.terminalModel, problem.terminalData, 1.0)
    return out


def contact_wrenches(problem: crocoddyl.ShootingProblem) -> list[dict[str, np.ndarray]]:
    """Contact wrench of every support foot at every knot, world-aligned axes at the sole."""
    out = []
    for model, data in zip(problem.runningModels, problem.runningDatas):
        if hasattr(model, "differential"):
            contacts = data.differential.multibody.contacts.contacts.todict()
        else:
            contacts = data.multibody.impulses.impulses.todict()
        out.append({name.split("/")[1]: np.array(c.f.vector) for name, c in contacts.items()})
    return out


def solve_plan(builder: ProblemBuilder, x0: np.ndarray, plan: Plan, config: SolverConfig = SolverConfig(),
               warm_start: tuple[list, list] | None = None) -> Solution:
    """Solve the plan from x0. ``warm_start`` = (xs, us) of a solved neighbour with the same
    knots; otherwise the kinematic guess."""
    problem = crocoddyl.ShootingProblem(x0, plan.models, plan.terminal)
    solver = crocoddyl.SolverBoxFDDP(problem)
    solver.th_stop = config.th_stop_per_knot * len(plan.models)
    log = crocoddyl.CallbackLogger()
    solver.setCallbacks([log])
    start = time.perf_counter()
    if warm_start is not None and len(warm_start[0]) == len(plan.models) + 1:
        xs = [np.array(x) for x in warm_start[0]]
        xs[0] = x0.copy()
        us = [np.array(u) for u in warm_start[1]]
    else:
        xs = kinematic_guess(builder, x0, plan)
        us = problem.quasiStatic(xs[:-1])
    converged = solver.solve(xs, us, config.max_iterations, False, config.init_reg)
    solve_s = time.perf_counter() - start
    xs, us = list(solver.xs), list(solver.us)
    problem.calc(xs, us)  # datas at the solution, for the logs below
    return Solution(
        converged=bool(converged), feasible=bool(solver.isFeasible), iterations=int(solver.iter),
        stop=float(solver.stop), cost=float(solver.cost), solve_s=solve_s,
        xs=np.array(xs), us=[np.array(u) for u in us], K=[np.array(k) for k in solver.K],
        knots=plan.knots, term_costs=term_costs(problem, builder.config.dt),
        forces=contact_wrenches(problem),
        history={"cost": list(log.costs), "stop": list(log.stops), "step": list(log.steps)},
    )
