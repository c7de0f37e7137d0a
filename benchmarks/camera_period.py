"""The ego camera at a WOLF-VLA checkpoint's own image period against every step: the same
episodes must give the same records, and the examination must be faster.

WOLF-VLA reads the frame only at a vision-language refresh (every ``vl_refresh_every``
steps), so the examiner renders only those (``WolfVLAEnv(camera_every=...)``,
``Policy.image_every``). Here each episode runs twice in this process, first with the
camera every step (the reference), then at the checkpoint's period: the steps, the
outcome, the end state and the robot's last configuration must agree to the bit, and the
wall-clock ratio is printed. Episodes are the protocol's first of each family asked for.

    .venv/bin/python benchmarks/camera_period.py --policy RUN/train [--preset small]
        [--families walk_forward turn ...]

Writes ``benchmarks/results/camera_period.md``.
"""

from __future__ import annotations

import argparse
import time

from results_file import Results


def main() -> None:
    from wolfvla.benchmark.lerobot_policy import LeRobotCheckpointPolicy
    from wolfvla.benchmark.protocol import episode_specs, get_benchmark, run_episode
    from wolfvla.task.references import ReferenceCache

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--policy", required=True, help="a WOLF-VLA checkpoint (a run's train/ folder)")
    parser.add_argument("--preset", default="small", help="the protocol whose episodes are run")
    parser.add_argument("--families", nargs="+", default=["walk_forward", "stairs_up", "squat"])
    parser.add_argument("--threads", type=int, default=1)
    args = parser.parse_args()

    policy = LeRobotCheckpointPolicy(args.policy, threads=args.threads)
    if not policy.needs_images or policy.image_every == 1:
        raise SystemExit(f"{args.policy} reads every frame (or none): nothing to compare")
    config = get_benchmark(args.preset)
    references = ReferenceCache()
    out = Results("camera_period", "The ego camera at the policy's image period against every step")
    out.line(f"{args.policy}: reads the frame every {policy.image_every} steps; {args.preset} protocol")
    period, totals, same = policy.image_every, {1: 0.0, policy.image_every: 0.0}, True
    for family in args.families:
        spec = next(s for s in episode_specs(config) if s.family == family)
        records = {}
        for every in (1, period):
            policy.image_every = every
            start = time.perf_counter()
            records[every] = run_episode(policy, spec, config, references)
            totals[every] += time.perf_counter() - start
        a, b = records[1], records[period]
        agree = all(a[k] == b[k] for k in ("steps", "success", "soft_success", "fell", "end"))
        same &= agree
        out.line(f"{family:16s} {a['steps']:4d} steps  success {a['success']!s:5s}  "
                 f"{'the same record' if agree else 'DIFFERENT: ' + str({k: (a[k], b[k]) for k in ('steps', 'end')})}")
    out.line(f"wall clock: every step {totals[1]:.1f} s, every {period} steps {totals[period]:.1f} s, "
             f"ratio {totals[1] / totals[period]:.2f} x")
    out.line("every record the same" if same else "RECORDS DIFFER: the period is wrong")
    out.write()
    if not same:
        raise SystemExit(1)


if __name__ == "__main__":
    main()
