#!/usr/bin/env bash
# DAgger with the default WOLF-VLA as the learner (issue 20): round 0 is the default's seed-0 run on
# the DART data (vla_small.py's eval/wolfvla/seed0: the defaults since 2026-12-25, 87.6% over seven;
# its examination copied in, not redone), rounds 1-3 collected by each round's WOLF-VLA (beta 0.3 per step, halved per round, labels
# from the step's knot, episodes cut 0.1 m from the plan), retrained from scratch as the learner was
# (25,000 steps x 256, its settings read from its wolfvla_train.json), each examined on the 210
# episodes. A WOLF-VLA validation costs what an exam does, so each round validates on 1 rollout per
# cell (42 episodes). Everything resumes: rerun this script after a cut.
set -x
cd "$(dirname "${BASH_SOURCE[0]}")/../../../.."
export OMP_NUM_THREADS=1
LEARNER=data/small/study/eval/wolfvla/seed0
OUT=data/small/dagger-wolfvla
ROUNDS=${ROUNDS:-3}
[ -f $OUT/eval/round-0/aggregate.csv ] || { mkdir -p $OUT/eval/round-0 &&
    find $LEARNER -maxdepth 1 -type f -exec cp {} $OUT/eval/round-0/ \; ; } || exit 1
.venv/bin/python benchmarks/dagger_small.py --policy $LEARNER/train --dataset data/small/dataset --out $OUT \
    --rounds $ROUNDS --validation-episodes 1 --workers 2 --records benchmarks/results/dagger/wolfvla
