"""Ad hoc: the round-1 clone retrained without the DAgger episodes' hold frames (after the plan's end)."""
import sys, numpy as np, torch
from pathlib import Path
import wolfvla.policy.clone.modeling_clone as mc
from wolfvla.policy.clone.configuration_clone import CloneConfig
ds = Path("data/small/dagger-clone/rounds/round-1/dataset")
orig = mc.load_pairs
def filtered(dataset, nominal_only=False):
    import pandas as pd
    from wolfvla.dataset import schema
    from wolfvla.dataset.writer import read_episodes_table
    from wolfvla.policy.clone.processor_clone import Goal, features
    root = Path(dataset); table = read_episodes_table(root)
    frames = pd.concat([pd.read_parquet(f) for f in sorted((root / "data").glob("chunk-*/file-*.parquet"))], ignore_index=True)
    plan_len = table[table.rollout == "nominal"].set_index("plan_id")["frames"].to_dict()
    xs, ys, dropped = [], [], 0
    for _, row in table.iterrows():
        part = frames[frames["episode_index"] == row["episode_index"]]
        if row["rollout"] == "dagger":
            keep = part["frame_index"] < plan_len[row["plan_id"]]
            dropped += int((~keep).sum()); part = part[keep]
        goal = Goal.from_instruction(row["instruction"])
        xs.append(features(np.stack(part[schema.STATE_KEY].to_numpy()), goal))
        ys.append(np.stack(part[schema.ACTION_KEY].to_numpy()).astype(np.float32))
    print("dropped hold frames:", dropped, file=sys.stderr)
    return np.concatenate(xs), np.concatenate(ys), table
mc.load_pairs = filtered
p = mc.train_clone(ds, CloneConfig(seed=int(sys.argv[1]) if len(sys.argv) > 1 else 0), out=sys.argv[2] if len(sys.argv) > 2 else "data/small/hold-test/clone.pt")
print(p.meta, file=sys.stderr)
