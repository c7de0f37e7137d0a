#!/usr/bin/env bash
# Clones with the clock feature (seconds since reset), 40 epochs, seeds 0-2, on the round-1
# aggregate this run's early learner collected (run.sh first), each examined on the protocol.
set -x
cd "$(dirname "${BASH_SOURCE[0]}")/../../../.."
export OMP_NUM_THREADS=1
DATA=data/small/dagger-early/rounds/round-1/dataset
for S in 1 2 0; do  # seed 0 last: its records came first (session 11); rerun, it checks they reproduce
    O=data/small/dagger-early/clock/seed$S
    [ -f $O/train/clone.pt ] || .venv/bin/wolfvla train --policy clone --preset small --dataset $DATA --seed $S \
        --set clock=true --out $O/train || exit 1
    [ -f $O/aggregate.csv ] || .venv/bin/wolfvla evaluate --policy clone --checkpoint $O/train/clone.pt \
        --preset small --dataset data/small/dataset --workers 2 --out $O || exit 1
    mkdir -p benchmarks/results/dagger/clone-early/clock/seed$S
    cp $O/{aggregate.csv,episodes.jsonl,protocol.json,summary.json,failures.md} benchmarks/results/dagger/clone-early/clock/seed$S/
done
