#!/usr/bin/env bash
# DAgger round 1 collected by an early learner (the clone of the DART data after 8000 steps,
# seed 0), every clone retrained 40 epochs on the aggregate (three seeds); beta 0.3, the
# defaults otherwise. Round 0's other seeds are the DART data's 40-epoch clones.
set -x
cd "$(dirname "${BASH_SOURCE[0]}")/../../../.."
export OMP_NUM_THREADS=1
L=data/small/early/clone-8k/clone.pt
[ -f $L ] || .venv/bin/wolfvla train --policy clone --preset small --dataset data/small/dataset --seed 0 \
    --steps 8000 --out "$(dirname $L)" || exit 1
.venv/bin/python benchmarks/dagger_small.py --policy $L --dataset data/small/dataset --out data/small/dagger-early \
    --rounds 1 --train-epochs 40 --workers 2 --train-seeds 1 2 --records benchmarks/results/dagger/clone-early
