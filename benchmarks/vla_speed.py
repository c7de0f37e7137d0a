"""WOLF-VLA speed on this machine, the default fast head beside the DiT: training
samples/s from the feature cache, and the closed-loop latency against the 30 ms step.

    .venv/bin/python benchmarks/vla_speed.py [--dataset DIR] [--threads 2] [--repeats 20] [--json PATH]

Closed loop runs at two rates: the action module (the fast head's one regression pass, its
task estimate following the state; the DiT's K Euler steps over its chunk) every step, the
vision-language refresh (E_vis on the current frame and the VL module; instruction tokens
are cached per text) every m steps, so the amortised
cost per step is action + refresh / m; it must fit in 30 ms (measured as the mean of
``select_action`` over whole refresh periods; the slowest step, a refresh, is shown
beside it: the refresh itself is not spread over the steps). Training speed is measured
on batches read from the cache as ``wolfvla train`` reads them, at each expert's own
batch size (256 for the MLP, 32 for the DiT), with the same fused AdamW; for the DiT
also with E_vis run on the fly (what training without the cache would pay; video
decoding, which it would also pay, is not counted). Ratios are to references measured
in the same run (the 30 ms budget; the DiT's cached training). ``--json`` writes the
default head's ``train_samples_per_s``, ``closed_loop_ms_per_step`` and
``closed_loop_slowest_step_ms`` (and the DiT's).
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

import torch

CONTROL_PERIOD_MS = 30.0
EXPERTS = ("mlp", "dit")


def wall_times(fn, calls: int, warmup: int) -> list[float]:
    """Wall milliseconds of each of ``calls`` consecutive ``fn()``, after ``warmup`` untimed."""
    for _ in range(warmup):
        fn()
    times = []
    for _ in range(calls):
        start = time.perf_counter()
        fn()
        times.append(1000 * (time.perf_counter() - start))
    return times


def timed(fn, repeats: int, warmup: int = 2) -> float:
    """Median wall time of ``fn()`` in milliseconds."""
    return statistics.median(wall_times(fn, repeats, warmup))


def stepped(fn, steps: int, warmup: int) -> tuple[float, float]:
    """(mean, slowest) wall milliseconds of ``fn()`` over ``steps`` consecutive calls: a
    closed loop's cost per step, its refresh steps included (a median would skip them)."""
    times = wall_times(fn, steps, warmup)
    return statistics.fmean(times), max(times)


# each expert as the package runs it: the fast head's defaults, and GR00T's layout flowing its chunk
LAYOUT = {"mlp": {}, "dit": {"head": "flow"}}


def closed_loop(expert: str, repeats: int) -> dict:
    from lerobot.configs.types import FeatureType, PolicyFeature

    from wolfvla.policy.vla.configuration_wolfvla import WolfVLAConfig
    from wolfvla.policy.vla.modeling_wolfvla import WolfVLAPolicy

    inputs = {"observation.state": PolicyFeature(FeatureType.STATE, (63,)),
              "observation.images.ego": PolicyFeature(FeatureType.VISUAL, (3, 224, 224))}
    config = WolfVLAConfig(input_features=inputs, device="cpu", push_to_hub=False, expert=expert,
                           output_features={"action": PolicyFeature(FeatureType.ACTION, (25,))}, **LAYOUT[expert])
    policy = WolfVLAPolicy(config).eval()
    image = torch.rand(1, 3, 224, 224)
    obs = {"observation.state": torch.zeros(1, 63), "observation.images.ego": image,
           "task": ["Walk forward <DIST>1.35 m</DIST> to the red cube."]}
    with torch.inference_mode():
        policy.vision_language(obs)  # loads the encoders, caches the instruction's tokens
        context = policy.vision_language(obs)
        refresh_ms = timed(lambda: policy.vision_language(obs, history=None), repeats)
        vision_ms = timed(lambda: policy.encoders.vision.forward_features(image), repeats)
        action_ms = timed(lambda: policy._sample(policy._condition(obs), context), repeats)
        policy.reset()
        loop_ms, worst_ms = stepped(lambda: policy.select_action(obs), 3 * repeats * config.vl_refresh_every,
                                    warmup=config.vl_refresh_every)
    return {"parameters": sum(p.numel() for p in policy.parameters()), "config": config, "action_ms": action_ms,
            "refresh_ms": refresh_ms, "vision_ms": vision_ms, "loop_ms": loop_ms, "worst_ms": worst_ms,
            "amortised_ms": action_ms + refresh_ms / config.vl_refresh_every}


def training(expert: str, dataset: Path, repeats: int, uncached: bool) -> dict:
    from wolfvla.policy.vla.cache import build_feature_cache
    from wolfvla.policy.vla.fast_head import TASK_DIM
    from wolfvla.policy.vla.modeling_wolfvla import WolfVLAPolicy
    from wolfvla.policy.vla.samples import CachedSamples
    from wolfvla.policy.vla.train import BATCH_SIZES, build_optimizer, make_config, training_phrasings
    from wolfvla.dataset.writer import read_episodes_table

    config = make_config(dataset, expert=expert, **LAYOUT[expert])
    table = read_episodes_table(dataset)
    phrasings = training_phrasings(table, config)
    texts = set(table["instruction"]) | {t for group in (phrasings or {}).values() for t in group}
    cache = build_feature_cache(dataset, config.vl_refresh_every, progress=True, texts=sorted(texts))
    unit = {"observation.state": {"mean": torch.zeros(63), "std": torch.ones(63)},
            "action": {"mean": torch.zeros(25), "std": torch.ones(25)}}
    samples = CachedSamples(dataset, cache, config, unit, phrasings=phrasings)
    if config.expert == "mlp" and config.vl_path == "task":  # the head's step reads the fitted estimates; the
        samples.task_estimate = torch.zeros(len(samples), TASK_DIM)  # fit itself runs once, before (task_fit.json)
    model = WolfVLAPolicy(config).train()
    optimizer = build_optimizer(config, model)
    batch_size = BATCH_SIZES[expert]

    def step(batch):
        loss, _ = model(batch)
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()

    def cached():
        step(samples.batch(torch.randint(len(samples), (batch_size,))))

    out = {"batch": batch_size, "cached_ms": timed(cached, max(repeats, 5), warmup=3)}
    if uncached:
        frames = len(config.frame_offsets)
        images = torch.rand(batch_size * frames, 3, 224, 224)

        def on_the_fly():  # the same step, E_vis run on every sample's frames instead of read from the cache
            batch = samples.batch(torch.randint(len(samples), (batch_size,)))
            with torch.no_grad():
                batch["vision_features"] = model.encoders.vision.forward_features(images).unflatten(
                    0, (batch_size, frames))
            step(batch)

        out["uncached_ms"] = timed(on_the_fly, 3, warmup=1)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--dataset", default="data/probe/dataset", help="a dataset to train from (its cache is "
                                                                         "built if missing)")
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--repeats", type=int, default=20)
    parser.add_argument("--json", type=Path, metavar="PATH", help="write the measured figures here")
    args = parser.parse_args()
    torch.set_num_threads(args.threads)

    loops = {expert: closed_loop(expert, args.repeats) for expert in EXPERTS}
    print(f"WOLF-VLA on {args.threads} threads; default expert mlp "
          f"({loops['mlp']['parameters'] / 1e6:.2f}M trained parameters) beside the DiT "
          f"({loops['dit']['parameters'] / 1e6:.2f}M); H=16, K=4, m=3")
    print(f"\n| closed loop, ms | mlp | dit | mlp / 30 ms step |\n|---|---:|---:|---:|")
    for key, name in (("action_ms", "action module (K Euler steps)"), ("refresh_ms", "vision-language refresh"),
                      ("vision_ms", "  of which E_vis on one frame"), ("amortised_ms", "amortised per step"),
                      ("loop_ms", "select_action, mean over steps (refreshes included)"),
                      ("worst_ms", "select_action, slowest step (a refresh)")):
        print(f"| {name} | {loops['mlp'][key]:.1f} | {loops['dit'][key]:.1f} | "
              f"{loops['mlp'][key] / CONTROL_PERIOD_MS:.2f} |")
    fits = loops["mlp"]["loop_ms"] <= CONTROL_PERIOD_MS
    print(f"\nthe default fits the 30 ms control step on average: {'yes' if fits else 'NO'}")
    figures = {"threads": args.threads, "closed_loop_ms_per_step": round(loops["mlp"]["loop_ms"], 2),
               "closed_loop_slowest_step_ms": round(loops["mlp"]["worst_ms"], 2),
               "dit_closed_loop_ms_per_step": round(loops["dit"]["loop_ms"], 2)}

    dataset = Path(args.dataset)
    if (dataset / "meta" / "info.json").exists():
        runs = {expert: training(expert, dataset, args.repeats, uncached=expert == "dit") for expert in EXPERTS}
        reference = runs["dit"]["cached_ms"] / runs["dit"]["batch"]
        print(f"\n| training, {args.threads} threads | batch | ms / step | samples/s | x DiT's samples/s |"
              f"\n|---|---:|---:|---:|---:|")
        rows = [("mlp from the feature cache", runs["mlp"]["batch"], runs["mlp"]["cached_ms"]),
                ("dit from the feature cache", runs["dit"]["batch"], runs["dit"]["cached_ms"]),
                ("dit, E_vis on the fly (no cache)", runs["dit"]["batch"], runs["dit"]["uncached_ms"])]
        for name, batch, ms in rows:
            print(f"| {name} | {batch} | {ms:.0f} | {1000 * batch / ms:.0f} | {reference / (ms / batch):.1f} |")
        figures["train_samples_per_s"] = round(1000 * runs["mlp"]["batch"] / runs["mlp"]["cached_ms"])
        figures["dit_train_samples_per_s"] = round(1000 * runs["dit"]["batch"] / runs["dit"]["cached_ms"])
    else:
        print(f"\n(no dataset at {dataset}: training speed not measured; benchmarks/vla_probe.py makes one)")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(figures, indent=1) + "\n")


if __name__ == "__main__":
    main()
