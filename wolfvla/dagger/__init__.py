"""DAgger with the optimal-control expert (Ross et al. 2011): a learned policy drives,
the OC feedback expert labels every state it visits, the labels join the dataset.

``config`` (DaggerConfig: beta per step or per episode, starts, fall cut), ``learner``
(the learner's observation and the mixed actor), ``rollout`` (one episode through
``wolfvla.sim.execute``), ``plans`` and ``slots`` (the round's work, staged and resumable as
generation's), ``collect`` (one round's dataset), ``label_quality`` (does the expert
recover from the visited states; the nearest-phase clock). The rounds (roll out, aggregate,
retrain, validate) are a study: ``wolfvla.studies.dagger``. Nothing here imports the
examiner: the learner is built by the benchmark's policy interface only.
"""

from wolfvla.dagger.config import BETA_MODES, LABEL_KNOTS, DaggerConfig, FallCut

__all__ = ["BETA_MODES", "LABEL_KNOTS", "DaggerConfig", "FallCut"]
