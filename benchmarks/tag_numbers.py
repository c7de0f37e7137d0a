"""Do the numbers inside the tags survive the tokenizer and the frozen MiniLM well enough
to act on? A ridge probe from frozen features to each tag's value, on held-out values.

    .venv/bin/python benchmarks/tag_numbers.py

Instructions come from the project's tasks and templates (``sample_task``,
``templates.render``): probes train on the training split's tasks and are scored on the
evaluation split's, whose parameters lie in the other bands of ``parameter_split`` (and
whose targets have other colours), so every held-out value is one the probe never saw.
Three feature sets: the tokens inside the quantity's tag, mean-pooled; the whole
sentence, mean-pooled; and ``fourier_features`` of the parsed value (the upper
reference). Also measures the longest instruction, in tokens, over every template and
paraphrase. Prints and writes ``benchmarks/results/tag_numbers.md``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np
from sklearn.metrics import r2_score
from sklearn.model_selection import GroupKFold

from wolfvla.files import write_text_atomically
from wolfvla.instructions.paraphrase import paraphrase
from wolfvla.instructions.templates import HEIGHT_TEMPLATES, TEMPLATES, height_value, render
from wolfvla.policy.vla.language import (NUMERIC_FIELDS, NUMERIC_SCALES, fourier_features, load_language_encoder,
                                         numeric_tag_values)
from wolfvla.scene.parameter_split import coordinates
from wolfvla.scene.tasks import PLACEMENTS, Task, sample_task

RESULTS = Path(__file__).resolve().parent / "results"
TRAIN, HELD_OUT = 120, 60  # tasks per family and split


def _radius(t: Task) -> float:
    return math.hypot(t.scene.target.x, t.scene.target.y)


def _bearing_deg(t: Task) -> float:
    return math.degrees(math.atan2(t.scene.target.y, t.scene.target.x))


@dataclass(frozen=True)
class Quantity:
    """One number a family's instruction carries: its tag, the NUMERIC_FIELDS entry that
    parses it (times ``unit`` in the quantity's unit), its true value, and the precision
    the task needs (as text; ``tol`` the number, None when not scored). ``signed``: left +."""

    family: str
    name: str
    tag: str
    field: str
    truth: Callable[[Task], float]
    need: str
    tol: float | None = None
    signed: bool = False
    unit: float = 1.0


_DEG = 180 / math.pi
_STAIRS = "none stated (treads 0.28-0.34 m)"
QUANTITIES = (
    Quantity("walk_forward", "target distance [m]", "DIST", "distance", _radius, "0.15 m (position)", 0.15),
    Quantity("side_walk", "lateral offset, left + [m]", "DIST", "lateral", lambda t: t.scene.target.y,
             "0.15 m (position)", 0.15, signed=True),
    Quantity("stairs_up", "distance to the stairs [m]", "DIST", "distance", lambda t: t.params["distance"], _STAIRS),
    Quantity("stairs_up", "step rise [m]", "HEIGHT", "height", lambda t: t.params["rise"], "0.03 m (sole_tol_m)", 0.03),
    Quantity("stairs_up_down", "distance to the stairs [m]", "DIST", "distance", lambda t: t.params["distance"],
             _STAIRS),
    Quantity("stairs_up_down", "step rise [m]", "HEIGHT", "height", lambda t: t.params["rise"],
             "0.03 m (sole_tol_m)", 0.03),
    Quantity("turn", "turn angle, left + [deg]", "DIST", "angle", _bearing_deg, "15 deg (heading)", 15.0,
             signed=True, unit=_DEG),
    Quantity("squat", "target distance [m]", "DIST", "distance", _radius, "not scored"),
    Quantity("squat", "squat CoM height [m]", "HEIGHT", "height", lambda t: t.params["height"],
             "0.02-0.05 m (20% of the 0.10-0.25 m depth)", 0.02),
    Quantity("walk_around", "target distance [m]", "DIST", "distance", _radius, "0.15 m (position)", 0.15),
    Quantity("walk_around", "target bearing, left + [deg]", "DIST", "angle", _bearing_deg,
             "2-7 deg (0.15 m at 1.2-4.2 m)", 4.0, signed=True, unit=_DEG),
)
ALPHAS = np.logspace(-3, 5, 17)
FEATURES = ("inside", "sentence", "fourier")


def instruction_with(task: Task, tags: tuple[str, ...], rng: np.random.Generator) -> str:
    """An instruction of the task from a template holding as many of ``tags`` as any does."""
    height = height_value(task)
    options = HEIGHT_TEMPLATES[task.family] if height is not None else TEMPLATES[task.family]
    held = [sum(("{dist}" if tag == "DIST" else "{height}") in o for tag in tags) for o in options]
    options = [o for o, n in zip(options, held) if n == max(held)]
    return render(options[int(rng.integers(len(options)))], task, height)


def pooled(encoder, texts: list[str], tags: tuple[str, ...], batch: int = 128) -> dict[str, np.ndarray]:
    """Mean of the frozen token states inside each tag (NaN where the text lacks it) and
    over the whole sentence ("sentence")."""
    out: dict[str, list] = {key: [] for key in (*tags, "sentence")}
    for start in range(0, len(texts), batch):
        chunk = texts[start:start + batch]
        states, mask = encoder(chunk)
        ids = encoder.encode(chunk)["input_ids"]
        for tag in tags:
            open_id, close_id = encoder.tag_ids[f"<{tag}>"], encoder.tag_ids[f"</{tag}>"]
            span = (((ids == open_id).cumsum(1) > 0) & ((ids == close_id).cumsum(1) == 0) & (ids != open_id))
            span = span.float()[..., None]
            out[tag].append(((states * span).sum(1) / span.sum(1)).numpy())
        out["sentence"].append(((states * mask[..., None]).sum(1) / mask.sum(1, keepdim=True)).numpy())
    return {key: np.concatenate(parts) for key, parts in out.items()}


def bands(task: Task) -> int:
    """The task's cell of parameter_split's bands: cross-validation holds out whole cells,
    as the held-out split does, so alpha is chosen for unseen values."""
    return hash(tuple(np.floor(coordinates(task.family, task.params)).astype(int).tolist()))


def _ridge(x: np.ndarray, y: np.ndarray, x_test: np.ndarray) -> np.ndarray:
    """Predictions [targets, alphas, n_test] of ridge regressions on standardised features
    for each column of y [n, targets] and each ALPHAS entry, from one eigendecomposition of
    the n x n Gram matrix (the dual form: fewer samples than features)."""
    x, x_test = x.astype(np.float64), x_test.astype(np.float64)
    mean, std = x.mean(0), x.std(0) + 1e-8
    train, test = (x - mean) / std, (x_test - mean) / std
    eigenvalues, q = np.linalg.eigh(train @ train.T)
    projected = (q.T @ (y - y.mean(0)))[:, :, None] / (eigenvalues[:, None, None] + ALPHAS)  # [n, m, a]
    coefficients = np.einsum("ik,kma->ima", q, projected)
    return np.einsum("ti,ima->mat", test @ train.T, coefficients) + y.mean(0)[:, None, None]


def _fit_predict(x, targets: list, groups, x_test) -> list[np.ndarray]:
    """Ridge predictions for x_test of each (y, loss) target, with the alpha of least loss
    under cross-validation that holds out whole groups (GroupKFold)."""
    y = np.stack([t for t, _ in targets], axis=1)
    losses = np.zeros((len(targets), len(ALPHAS)))
    for fit, held in GroupKFold(min(5, len(set(groups)))).split(x, y, groups):
        pred = _ridge(x[fit], y[fit], x[held])
        losses += [[loss(y[held, m], p) for p in pred[m]] for m, (_, loss) in enumerate(targets)]
    pred = _ridge(x, y, x_test)
    return [pred[m, int(np.argmin(losses[m]))] for m in range(len(targets))]


def _mae(y, pred) -> float:
    return float(np.mean(np.abs(pred - y)))


def _side_error(side, pred) -> float:
    return float(np.mean(np.sign(pred) != side))


def probe(train: tuple, test: tuple, tol: float | None, signed: bool) -> tuple:
    """Held-out (MAE, R^2, share within tol or None, side accuracy or None) of a ridge probe; a signed
    quantity is the sign of a ridge side probe (on +-1) times a ridge magnitude probe."""
    (x, y, groups), (x_test, y_test) = train, test
    side_accuracy = None
    if signed:
        side, magnitude = _fit_predict(x, [(np.sign(y), _side_error), (np.abs(y), _mae)], groups, x_test)
        pred = np.sign(side) * magnitude
        side_accuracy = float(np.mean(np.sign(side) == np.sign(y_test)))
    else:
        (pred,) = _fit_predict(x, [(y, _mae)], groups, x_test)
    within = float(np.mean(np.abs(pred - y_test) < tol)) if tol is not None else None
    return _mae(y_test, pred), r2_score(y_test, pred), within, side_accuracy


def number_pieces(encoder, text: str, tag: str) -> set[str]:
    tokens = encoder.tokens(text)
    inside = tokens[tokens.index(f"<{tag}>") + 1:tokens.index(f"</{tag}>")]
    return {t for t in inside if any(c.isdigit() for c in t)}


def longest_instruction(encoder, tasks: list[Task]) -> tuple[int, str]:
    """Token count ([CLS], [SEP] included) of the longest text any template or paraphrase makes."""
    rng = np.random.default_rng(1)
    texts = []
    for task in tasks:
        height = height_value(task)
        for template in TEMPLATES[task.family] + (HEIGHT_TEMPLATES.get(task.family, []) if height else []):
            text = render(template, task, height if "{height}" in template else None)
            texts += [text] + [paraphrase(text, task, rng, split) for split in ("train", "eval", "eval")]
    counts = [len(ids) for ids in encoder.tokenizer(texts)["input_ids"]]
    i = int(np.argmax(counts))
    return counts[i], texts[i]


@dataclass
class Row:
    """One quantity's measurement: sample counts, value range, the held-out share with
    unseen number pieces, scores per feature set, and the parser's largest error."""

    quantity: Quantity
    n_train: int
    n_test: int
    low: float
    high: float
    unseen: float
    scores: dict
    parse_error: float


def measure_family(encoder, k: int, family: str, rng: np.random.Generator) -> tuple[list[Row], str, list[Task]]:
    """The family's rows, one of its instructions and its tasks."""
    quantities = [q for q in QUANTITIES if q.family == family]
    tags = tuple(dict.fromkeys(q.tag for q in quantities))
    data = {}
    for split, count in (("train", TRAIN), ("eval", HELD_OUT)):
        tasks = [sample_task(family, 1000 * k + s, split=split, distractors=0) for s in range(count)]
        texts = [instruction_with(t, tags, rng) for t in tasks]
        data[split] = (tasks, texts, pooled(encoder, texts, tags))
    rows = []
    for q in quantities:
        column = NUMERIC_FIELDS.index(q.field)
        sets = {}
        for split, (tasks, texts, features) in data.items():
            keep = [i for i, text in enumerate(texts) if f"<{q.tag}>" in text]
            parsed = np.array([numeric_tag_values(texts[i])[column] for i in keep])
            y = np.array([q.truth(tasks[i]) for i in keep])
            sets[split] = {"inside": features[q.tag][keep], "sentence": features["sentence"][keep],
                           "fourier": fourier_features(parsed, scales=NUMERIC_SCALES[column]), "y": y,
                           "groups": [bands(tasks[i]) for i in keep], "texts": [texts[i] for i in keep],
                           "parse_error": float(np.max(np.abs(parsed * q.unit - y)))}
        train, test = sets["train"], sets["eval"]
        scores = {key: probe((train[key], train["y"], train["groups"]), (test[key], test["y"]), q.tol, q.signed)
                  for key in FEATURES}
        seen = set().union(*(number_pieces(encoder, t, q.tag) for t in train["texts"]))
        unseen = float(np.mean([bool(number_pieces(encoder, t, q.tag) - seen) for t in test["texts"]]))
        y = np.concatenate([train["y"], test["y"]])
        rows.append(Row(q, len(train["y"]), len(test["y"]), float(y.min()), float(y.max()), unseen, scores,
                        max(train["parse_error"], test["parse_error"])))
    return rows, data["train"][1][0], data["train"][0] + data["eval"][0]


def _cell(score) -> str:
    mae, r2, within, _ = score
    return f"{mae:.3g} / {r2:.2f}" + (f" / {100 * within:.0f}%" if within is not None else "")


def report(rows: list[Row], pieces: list[str], longest: tuple[int, str], elapsed: float) -> str:
    table = ["| family | quantity | range | n train / held-out | held-out with unseen number pieces | "
             "needed precision | inside tag: MAE / R2 / within tol | sentence: MAE / R2 / within tol | "
             "Fourier(parsed): MAE / R2 / within tol |", "|---|---|---|---|---|---|---|---|---|"]
    sides = ["| family | quantity | inside tag | sentence | Fourier(parsed) |", "|---|---|---|---|---|"]
    for r in rows:
        q = r.quantity
        table.append(f"| {q.family} | {q.name} | {r.low:.3g} .. {r.high:.3g} | {r.n_train} / {r.n_test} | "
                     f"{100 * r.unseen:.0f}% | {q.need} | " + " | ".join(_cell(r.scores[k]) for k in FEATURES) + " |")
        if q.signed:
            sides.append(f"| {q.family} | {q.name} | "
                         + " | ".join(f"{100 * r.scores[k][3]:.0f}%" for k in FEATURES) + " |")
    metres = max(r.parse_error for r in rows if r.quantity.unit == 1.0)
    degrees = max(r.parse_error for r in rows if r.quantity.unit != 1.0)
    return "\n".join([
        "# Do tag numbers survive the tokenizer and the frozen MiniLM?", "",
        f"Command: `.venv/bin/python benchmarks/tag_numbers.py` ({elapsed:.0f} s on 2 shared CPU cores, "
        "one torch thread, loading included).", "",
        f"Ridge probes on standardised features, trained on {TRAIN} training-split tasks per family and scored "
        f"on {HELD_OUT} evaluation-split tasks, whose parameters lie in the bands the training split never uses "
        "(`wolfvla.scene.parameter_split`; their targets have other colours too). Alpha comes from 5-fold "
        "cross-validation that holds out whole band cells, as the held-out split does (plain leave-one-out "
        "picks an alpha that memorises the number pieces). A signed quantity (side-step, turn, bearing) is "
        "predicted as the sign of a ridge left/right probe times a ridge probe of its magnitude: a linear "
        "read-out cannot multiply the two words. One instruction per task, from a template holding the "
        "family's tags; a row keeps those holding its tag. Truth from the task's geometry (the tags round to "
        "0.01 m and 1 deg). Within tol: held-out share with |error| below the needed precision (squat: 0.02 m, "
        "the shallowest squat's; walk_around bearing: 4 deg, 0.15 m at 2.1 m). Unseen number pieces: held-out "
        "instructions whose tag holds a number piece (e.g. `35` of `1.35`) that no training instruction has.", "",
        "Token pieces (the tag tokens are whole; numbers are WordPiece: digits, '.', digits):", "", *pieces, "",
        *table, "", "Left/right accuracy of the side probe on held-out tasks:", "", *sides, "",
        f"Longest instruction over every template and train/eval paraphrase of a quarter of these tasks: "
        f"{longest[0]} tokens ([CLS], [SEP] included): `{longest[1]}`.",
        f"Parsing (`numeric_tag_values`) reads every value back within {metres:.3f} m and {degrees:.2f} deg of "
        "the truth (the tags' rounding).", "",
        "Reading (of the run above; seeds are fixed): the side (left/right) and the coarse size of a number "
        "survive, a policy-grade value mostly does not. Where the held-out numbers reuse training pieces (step "
        "rise: the checkerboard over rise, tread and distance puts every rise band in both splits; turn: the "
        "band parity flips with the sign, so each degree token is seen on the other side) a linear read-out of "
        "the tag's tokens is within tolerance; distances are read to 0.14-0.24 m MAE "
        "against a 0.15 m tolerance, the walk_around bearing to about 12 deg against 2-7 deg, and the squat "
        "height, whose held-out hundredths never occur in training, not at all (R2 about 0.1). The parsed value's "
        "Fourier features are within tolerance everywhere: the case for `numeric_tags`.", ""])


def main() -> None:
    start = time.perf_counter()
    encoder = load_language_encoder()
    rng = np.random.default_rng(0)
    rows, pieces, tasks = [], [], []
    for k, family in enumerate(PLACEMENTS):
        family_rows, example, family_tasks = measure_family(encoder, k, family, rng)
        rows += family_rows
        pieces.append(f"- `{example}` -> {' '.join(encoder.tokens(example))}")
        tasks += family_tasks
    longest = longest_instruction(encoder, tasks[::4])
    text = report(rows, pieces, longest, time.perf_counter() - start)
    write_text_atomically(RESULTS / "tag_numbers.md", text)
    print(text)


if __name__ == "__main__":
    main()
