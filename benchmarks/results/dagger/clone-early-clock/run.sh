#!/usr/bin/env bash
# DAgger rounds 2 and 3 after clone-early's round 1, with clock clones: the learner that
# collects round 2 is the clock clone (seed 0, 40 epochs) of clone-early's round-1
# aggregate, and every round's clones train as it was (the clock, 40 epochs; seeds 0-2).
# beta 0.3 halved per round, by the round's number (round 2: 0.15). Needs ../clone-early/run.sh
# and ../clone-early/clock.sh first; their clock clones are this run's round 1 (copied in,
# not retrained).
set -x
cd "$(dirname "${BASH_SOURCE[0]}")/../../../.."
export OMP_NUM_THREADS=1
AGG=data/small/dagger-early/rounds/round-1/dataset
OUT=data/small/dagger-early-clock
for S in 0 1 2; do  # round 1's examinations, as dagger_small lays them out
    F=$OUT/eval/round-1$([ $S = 0 ] || echo "-seed$S")
    [ -f $F/aggregate.csv ] || { mkdir -p $F && cp -r data/small/dagger-early/clock/seed$S/. $F/; } || exit 1
done
.venv/bin/python benchmarks/dagger_small.py --policy $OUT/eval/round-1/train/clone.pt --dataset $AGG --out $OUT \
    --rounds 2 --train-epochs 40 --workers 2 --train-seeds 1 2 --records benchmarks/results/dagger/clone-early-clock
