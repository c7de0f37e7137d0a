"""Ad hoc: round 2's dataset (clone-plan) with each DAgger episode cut at its first frame
farther than MAX m (phase distance at its knot) from the plan; the clone retrained."""
import sys, numpy as np
from pathlib import Path
import wolfvla.policy.clone.modeling_clone as mc
from wolfvla.policy.clone.configuration_clone import CloneConfig
from wolfvla.dagger.coverage import dataset_coverage
ds = Path("data/small/dagger-clone-plan/rounds/round-2/dataset")
MAX = float(sys.argv[1]); seed = int(sys.argv[2]); out = sys.argv[3]
cov = dataset_coverage(ds)
def filtered(dataset, nominal_only=False):
    import pandas as pd
    from wolfvla.dataset import schema
    from wolfvla.dataset.writer import read_episodes_table
    from wolfvla.policy.clone.processor_clone import Goal, features
    root = Path(dataset); table = read_episodes_table(root)
    frames = pd.concat([pd.read_parquet(f) for f in sorted((root / "data").glob("chunk-*/file-*.parquet"))], ignore_index=True)
    xs, ys, dropped = [], [], 0
    for _, row in table.iterrows():
        part = frames[frames["episode_index"] == row["episode_index"]].sort_values("frame_index")
        if row["rollout"] == "dagger":
            far = cov[cov.episode_index == row["episode_index"]]["phase_m"].to_numpy() > MAX
            cut = int(np.argmax(far)) if far.any() else len(part)
            dropped += len(part) - cut; part = part.iloc[:cut]
        if not len(part): continue
        goal = Goal.from_instruction(row["instruction"])
        xs.append(features(np.stack(part[schema.STATE_KEY].to_numpy()), goal))
        ys.append(np.stack(part[schema.ACTION_KEY].to_numpy()).astype(np.float32))
    print("dropped far frames:", dropped, file=sys.stderr)
    return np.concatenate(xs), np.concatenate(ys), table
mc.load_pairs = filtered
p = mc.train_clone(ds, CloneConfig(seed=seed), out=out)
print(p.meta, file=sys.stderr)
