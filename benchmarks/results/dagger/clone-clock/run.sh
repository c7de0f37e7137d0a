#!/usr/bin/env bash
# the clone with a clock feature (seconds since reset), 40 epochs, seed 0, on the DART data
set -x
cd /work/main
export OMP_NUM_THREADS=1
O=data/small/clock/dart-seed0
[ -f $O/train/clone.pt ] || .venv/bin/wolfvla train --policy clone --preset small --dataset data/small/dataset --seed 0 --set clock=true --out $O/train || exit 1
[ -f $O/eval/aggregate.csv ] || .venv/bin/wolfvla evaluate --policy clone --checkpoint $O/train/clone.pt --preset small --dataset data/small/dataset --workers 2 --out $O/eval
