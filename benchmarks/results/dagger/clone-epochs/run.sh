#!/usr/bin/env bash
# the clone's training length on each round's aggregate (clone-cut's datasets), closed loop on the small protocol.
# The rows r1-steps24k-seed1 and r0-steps24k-seed1 were not run (stopped for the new DAgger run).
# study-clone-40-epochs: .venv/bin/wolfvla evaluate --policy clone --preset small --dataset data/small/dataset --workers 2 --out data/small/study/eval/clone
set -x
cd /work/main
export OMP_NUM_THREADS=1
R=data/small/dagger-clone-cut/rounds
run() { # dataset out seed steps
  [ -f $2/train/clone.pt ] || .venv/bin/wolfvla train --policy clone --preset small --dataset $1 --seed $3 --steps $4 --out $2/train || return 1
  [ -f $2/eval/aggregate.csv ] || .venv/bin/wolfvla evaluate --policy clone --checkpoint $2/train/clone.pt --preset small --dataset $1 --workers 2 --out $2/eval
}
O=data/small/dagger-diag
run $R/round-2/dataset $O/r2-steps24k 0 24000
run $R/round-1/dataset $O/r1-steps24k 0 24000
run data/small/dataset $O/r0-steps24k 0 24000
run $R/round-2/dataset $O/r2-steps24k-seed1 1 24000
run $R/round-2/dataset $O/r2-steps24k-seed2 2 24000
run $R/round-2/dataset $O/r2-steps48k 0 48000
run $R/round-1/dataset $O/r1-steps24k-seed1 1 24000
run data/small/dataset $O/r0-steps24k-seed1 1 24000
