"""Flow matching as the paper's eqs. (4)-(6), in GR00T's convention (tau = 0 is noise).

a_tau = tau a + (1 - tau) eps; the network predicts the velocity v = a - eps; sampling
integrates da/dtau = v from tau = 0 with K Euler steps. GR00T and pi0 do not draw tau
uniformly: tau = 0.999 (1 - u), u ~ Beta(1.5, 1), weights the noisy end, and it is the
schedule that walked in the walk-forward prototype where U(0, 1) stumbled (47/50 against
35/50 held-out walks at 25k steps; ``wolfvla ablate --variants time_uniform`` re-measures it).
"""

from __future__ import annotations

from typing import Callable

import torch
from torch import Tensor


def sample_time(batch: int, schedule: str, alpha: float = 1.5, beta: float = 1.0, time_max: float = 0.999,
                generator: torch.Generator | None = None, device=None) -> Tensor:
    """Flow times in [0, 1) for a batch: ``beta`` (GR00T) or ``uniform`` (the paper's literal eq.)."""
    if schedule == "uniform":
        return torch.rand(batch, generator=generator, device=device)
    if schedule != "beta":
        raise ValueError(f"unknown time schedule {schedule!r}")
    # Beta(alpha, beta) from two Gamma draws would ignore the generator; the inverse-CDF
    # route needs beta == 1 (then F^-1(x) = x^(1/alpha)), which is GR00T's setting
    if beta != 1.0:
        u = torch.distributions.Beta(alpha, beta).sample((batch,)).to(device)
    else:
        u = torch.rand(batch, generator=generator, device=device) ** (1.0 / alpha)
    return time_max * (1.0 - u)


def interpolate(actions: Tensor, noise: Tensor, tau: Tensor) -> tuple[Tensor, Tensor]:
    """(a_tau, target velocity) for clean actions [B, H, A], noise like them, tau [B]."""
    t = tau.view(-1, *([1] * (actions.dim() - 1)))
    return t * actions + (1.0 - t) * noise, actions - noise


def euler_sample(velocity: Callable[[Tensor, Tensor], Tensor], start: Tensor, steps: int) -> Tensor:
    """Integrate ``velocity(a_tau, tau)`` from tau = 0 (``start``) to 1 with ``steps`` Euler steps."""
    a, dt = start, 1.0 / steps
    for k in range(steps):
        tau = torch.full((a.shape[0],), k * dt, dtype=a.dtype, device=a.device)
        a = a + dt * velocity(a, tau)
    return a
