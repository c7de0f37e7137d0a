"""Figures of WOLF-VLA: its architecture as a block diagram (with the parameter count of
each trained part) and a strip of ego frames from a closed-loop rollout."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import FancyBboxPatch


def _count(module) -> str:
    n = sum(p.numel() for p in module.parameters())
    return f"{n / 1e6:.2f}M" if n >= 1e5 else f"{n / 1e3:.0f}k"


def _dit_boxes(policy, trained: str) -> dict:
    c = policy.config
    return {"adapter": (2.7, 1.5, f"VL adapter: projections\n+ {c.adapter_layers} self-attn layer(s)\n"
                                  f"{_count(policy.vl)}", trained),
            "proprio": (2.7, 0.0, f"proprio MLP -> 1 token\n{_count(policy.expert.state)}", trained),
            "dit": (4.05, 0.8, f"D_act: DiT x {c.expert_layers}\nAdaLN(tau), cross/self attn\n"
                               f"{_count(policy.expert)}", trained)}


def _mlp_boxes(policy, trained: str) -> dict:
    from wolfvla.policy.vla.modeling_wolfvla import encoded_state_dim

    c = policy.config
    vl = policy.task if policy.task is not None else policy.summary
    if policy.task is not None:  # vl_path="task": a goal regressed from vision, words and numbers
        summary = f"task estimate ({c.task_frame})\ngoal offset, heading\n{_count(policy.task)}"
    else:
        summary = "no VL path" if policy.summary is None else (
            f"VL summary ({c.vl_path})\n{policy.summary.dim} values\n{_count(policy.summary)}")
    state = {"clone": "clone features", "body": f"body state ({encoded_state_dim('body')})",
             "body_family": "body state + family"}.get(c.state_encoding, f"state ({c.robot_state_feature.shape[0]})")
    numbers = ("\n+ tag numbers" if c.head_dist_numbers else "\n+ tag flags, height") if c.numeric_tags else ""
    return {"adapter": (2.7, 1.5, summary, trained if vl is not None else "white"),
            "proprio": (2.7, 0.0, f"conditioning:\n{state}{numbers}", "white"),
            "dit": (4.05, 0.8, f"D_act: {c.head} MLP\n{c.mlp_layers} x {c.mlp_width}"
                               f"{'' if c.film == 'none' else ', FiLM(' + c.film + ')'}\n"
                               f"{'gated VL, ' if c.vl_path == 'gated' else ''}{_count(policy.head)}", trained)}


def architecture_figure(policy, path: Path | str | None = None):
    """Blocks from the inputs to the action chunk; frozen parts grey, trained ones blue."""
    c = policy.config
    frozen, trained = "#d9d9d9", "#cfe2f3"
    boxes = {  # name: (x, y, text, colour)
        "image": (0.0, 2.0, f"ego image {c.image_size} px\n+ {c.vision_history} earlier "
                            f"(every {c.vision_history_gap * c.vl_refresh_every} steps)", "white"),
        "text": (0.0, 1.0, "instruction\n<DIST>, <HEIGHT> tags", "white"),
        "state": (0.0, 0.0, f"state q, v ({c.robot_state_feature.shape[0]})", "white"),
        "evis": (1.35, 2.0, "E_vis EfficientNet-Lite0\n(frozen) 7x7x1280", frozen),
        "elang": (1.35, 1.0, "E_lang all-MiniLM-L6-v2\n(frozen) tokens x 384", frozen),
        **(_dit_boxes(policy, trained) if c.expert == "dit" else _mlp_boxes(policy, trained)),
        "out": (5.4, 0.8, f"{c.chunk_size} x {c.action_feature.shape[0]} chunk\n"
                          f"{f'{c.num_inference_steps} Euler steps' if c.head == 'flow' else 'one pass'} "
                          f"({c.head})\nexecute {c.n_action_steps}", "white"),
    }
    arrows = [("image", "evis"), ("text", "elang"), ("evis", "adapter"), ("elang", "adapter"),
              ("state", "proprio"), ("adapter", "dit"), ("proprio", "dit"), ("dit", "out")]
    if getattr(policy, "task", None) is not None and policy.task.needs_state:  # the pose moves its goal
        arrows.append(("state", "adapter"))
    fig, ax = plt.subplots(figsize=(9, 3.4))
    w, h = 1.15, 0.7
    for x, y, text, colour in boxes.values():
        ax.add_patch(FancyBboxPatch((x, y), w, h, boxstyle="round,pad=0.02", fc=colour, ec="0.3"))
        ax.text(x + w / 2, y + h / 2, text, ha="center", va="center", fontsize=7)
    for a, b in arrows:
        (xa, ya, *_), (xb, yb, *_) = boxes[a], boxes[b]
        ax.annotate("", (xb, yb + h / 2), (xa + w, ya + h / 2), arrowprops=dict(arrowstyle="->", color="0.3"))
    ax.text(3.2, 2.45, f"refreshed every m = {c.vl_refresh_every} steps", fontsize=7, color="0.35")
    ax.text(4.1, 0.1, "every 30 ms step", fontsize=7, color="0.35")
    ax.set_xlim(-0.1, 6.7)
    ax.set_ylim(-0.15, 2.85)
    ax.axis("off")
    fig.tight_layout()
    if path is not None:
        fig.savefig(path, dpi=120)
    return fig


def ego_strip(frames: list[np.ndarray], times_s: list[float], title: str, path: Path | str | None = None):
    """A row of ego frames with their times."""
    fig, axes = plt.subplots(1, len(frames), figsize=(1.6 * len(frames), 1.9))
    for ax, frame, t in zip(np.atleast_1d(axes), frames, times_s):
        ax.imshow(frame)
        ax.set_title(f"{t:.1f} s", fontsize=7)
        ax.axis("off")
    fig.suptitle(title, fontsize=8)
    fig.tight_layout()
    if path is not None:
        fig.savefig(path, dpi=110)
    return fig
