"""Seeding a stochastic policy's draws per episode, for whoever rolls policies out (the
examiner, DAgger's rounds)."""

from __future__ import annotations

import sys


def seed_sampling(seed: int) -> None:
    """Seed torch's global generator (a flow policy's starting noise, dropout) from the
    episode's seed, so that a stochastic policy's episode is the same in any process and
    in any order: the protocol stays reproducible, episode by episode. Call it after the
    policy's ``reset``: a checkpoint loads there on its first episode, and building its
    network draws from the generator (seeded before, that episode's draws differed from
    every later one's in the same process). Nothing to seed when torch was never
    imported (no policy of this process uses it)."""
    if "torch" in sys.modules:
        sys.modules["torch"].manual_seed(seed)
