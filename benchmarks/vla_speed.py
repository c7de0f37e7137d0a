"""WOLF-VLA speed on this machine: training samples/s with and without the feature cache,
and the closed-loop latency against the 30 ms control step.

    .venv/bin/python benchmarks/vla_speed.py [--dataset DIR] [--threads 2] [--repeats 20]

Closed loop runs at two rates: the action module (state token + K Euler steps of the
DiT over an H-step chunk) every step, the vision-language refresh (E_vis on the current
frame + the adapter; instruction tokens are cached per text) every m steps, so the
amortised cost per step is action + refresh / m; it must fit in 30 ms. Training speed
is measured on the same batches read from the cache (as ``wolfvla train`` does) and
encoded from images on the fly (what training without the cache would pay for E_vis;
video decoding, which it would also pay, is not counted). Results are printed as ratios
to references measured in the same run (the 30 ms budget; the cached training step).
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import torch

CONTROL_PERIOD_MS = 30.0


def timed(fn, repeats: int, warmup: int = 2) -> float:
    """Median wall time of ``fn()`` in milliseconds."""
    for _ in range(warmup):
        fn()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(1000 * (time.perf_counter() - start))
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--dataset", default="data/benchmark/clone_feedback/dataset")
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--repeats", type=int, default=20)
    parser.add_argument("--batch", type=int, default=32)
    args = parser.parse_args()
    torch.set_num_threads(args.threads)

    from lerobot.configs.types import FeatureType, PolicyFeature

    from wolfvla.policy.vla.configuration_wolfvla import WolfVLAConfig
    from wolfvla.policy.vla.modeling_wolfvla import WolfVLAPolicy

    inputs = {"observation.state": PolicyFeature(FeatureType.STATE, (63,)),
              "observation.images.ego": PolicyFeature(FeatureType.VISUAL, (3, 224, 224))}
    config = WolfVLAConfig(input_features=inputs, device="cpu", push_to_hub=False,
                           output_features={"action": PolicyFeature(FeatureType.ACTION, (25,))})
    policy = WolfVLAPolicy(config).eval()
    instruction = "Walk forward <DIST>1.35 m</DIST> to the red cube."
    image = torch.rand(1, 3, 224, 224)
    obs = {"observation.state": torch.zeros(1, 63), "observation.images.ego": image, "task": [instruction]}
    print(f"WOLF-VLA: {sum(p.numel() for p in policy.parameters()) / 1e6:.2f}M trained parameters, "
          f"H={config.chunk_size}, K={config.num_inference_steps}, m={config.vl_refresh_every}, "
          f"{args.threads} threads")

    with torch.inference_mode():
        policy.vision_language(obs)  # loads the encoders, caches the instruction's tokens
        context = policy.vision_language(obs)
        refresh_ms = timed(lambda: policy.vision_language(obs, history=None), args.repeats)
        vision_ms = timed(lambda: policy.encoders.vision.forward_features(image), args.repeats)
        action_ms = timed(lambda: policy._sample(policy.expert.state_token(obs["observation.state"]), *context),
                          args.repeats)
        policy.reset()
        loop_ms = timed(lambda: policy.select_action(obs), 3 * args.repeats, warmup=3)
    amortised = action_ms + refresh_ms / config.vl_refresh_every
    rows = [("action module (state token + K Euler steps)", action_ms),
            ("vision-language refresh (E_vis + adapter)", refresh_ms),
            ("  of which E_vis on one frame", vision_ms),
            (f"amortised per step (action + refresh / {config.vl_refresh_every})", amortised),
            ("select_action, measured over steps", loop_ms)]
    print(f"\n| closed loop, {args.threads} threads | ms | / 30 ms step |\n|---|---:|---:|")
    for name, ms in rows:
        print(f"| {name} | {ms:.1f} | {ms / CONTROL_PERIOD_MS:.2f} |")
    print(f"\nfits the 30 ms control step: {'yes' if amortised <= CONTROL_PERIOD_MS else 'NO'}")

    dataset = Path(args.dataset)
    if not (dataset / "meta" / "info.json").exists():
        print(f"\n(no dataset at {dataset}: training speed not measured)")
        return
    from wolfvla.policy.vla.cache import build_feature_cache
    from wolfvla.policy.vla.samples import CachedSamples
    from wolfvla.policy.vla.train import make_config

    train_config = make_config(dataset)
    cache = build_feature_cache(dataset, train_config.vl_refresh_every, progress=True)
    unit = {"mean": torch.zeros(63), "std": torch.ones(63)}
    samples = CachedSamples(dataset, cache, train_config, {"observation.state": unit,
                                                           "action": {"mean": torch.zeros(25), "std": torch.ones(25)}})
    model = WolfVLAPolicy(train_config)
    optimizer = train_config.get_optimizer_preset().build(model.parameters())
    model.train()

    def step(batch):
        loss, _ = model(batch)
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()

    def cached():
        step(samples.batch(torch.randint(len(samples), (args.batch,))))

    frames = len(train_config.frame_offsets)
    images = torch.rand(args.batch * frames, 3, 224, 224)

    def uncached():  # the same step, E_vis run on every sample's frames instead of read from the cache
        batch = samples.batch(torch.randint(len(samples), (args.batch,)))
        with torch.no_grad():
            batch["vision_features"] = model.encoders.vision.forward_features(images).unflatten(0, (args.batch, frames))
        step(batch)

    cached_ms = timed(cached, max(args.repeats // 2, 5))
    uncached_ms = timed(uncached, 3, warmup=1)
    print(f"\n| training, batch {args.batch}, {args.threads} threads | ms / step | samples/s | "
          f"x cached |\n|---|---:|---:|---:|")
    for name, ms in (("from the feature cache", cached_ms), ("E_vis on the fly (no cache)", uncached_ms)):
        print(f"| {name} | {ms:.0f} | {1000 * args.batch / ms:.0f} | {ms / cached_ms:.1f} |")


if __name__ == "__main__":
    main()
