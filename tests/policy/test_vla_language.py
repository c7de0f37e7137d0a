"""The frozen instruction encoder: whole tag tokens, identical features in every process,
a correct padding mask, no gradients; the tags' numbers parsed for every family."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
import torch

from wolfvla.instructions.paraphrase import paraphrase
from wolfvla.instructions.templates import HEIGHT_TEMPLATES, TEMPLATES, height_value, render
from wolfvla.policy.vla.language import (NUMERIC_FIELDS, NUMERIC_SCALES, TAG_TOKENS, LanguageEncoder,
                                         fourier_features, language_fingerprint, load_language_encoder,
                                         numeric_feature_dim, numeric_tag_features, numeric_tag_presence,
                                         numeric_tag_values)
from wolfvla.scene.tasks import PLACEMENTS, sample_task

WALK = "Walk forward <DIST>1.35 m</DIST> to the red cube."
STAIRS = "Climb the <HEIGHT>0.13 m</HEIGHT> steps of the red double staircase <DIST>1.96 m</DIST> ahead."
PLAIN = "Squat down in front of the red box and stand up again."


@pytest.fixture(scope="module")
def encoder():
    return load_language_encoder()


def test_tag_tokens_stay_whole_and_numbers_remain(encoder):
    tokens = encoder.tokens(STAIRS)
    for tag in TAG_TOKENS:
        assert tokens.count(tag) == 1, tokens
    assert not {"<", ">", "/", "di", "##st", "height"} & set(tokens), tokens
    start = tokens.index("<DIST>")
    assert tokens[start:start + 6] == ["<DIST>", "1", ".", "96", "m", "</DIST>"]
    start = tokens.index("<HEIGHT>")
    assert tokens[start:start + 6] == ["<HEIGHT>", "0", ".", "13", "m", "</HEIGHT>"]
    assert encoder.tokens(WALK)[:9] == ["[CLS]", "walk", "forward", "<DIST>", "1", ".", "35", "m", "</DIST>"]
    assert min(encoder.tag_ids.values()) >= 30522  # added after the WordPiece vocabulary


def test_tag_embeddings_are_the_mean_of_their_former_pieces(encoder):
    weight = encoder.model.get_input_embeddings().weight
    assert weight.shape[0] == len(encoder.tokenizer)
    pieces = encoder.tokenizer.convert_tokens_to_ids(["<", "di", "##st", ">"])
    torch.testing.assert_close(weight[encoder.tag_ids["<DIST>"]], weight[pieces].mean(0), rtol=0, atol=0)


def test_two_encoders_built_apart_give_identical_features(encoder):
    other = LanguageEncoder()
    assert other is not encoder
    texts = [WALK, STAIRS, PLAIN]
    (a, mask_a), (b, mask_b) = encoder(texts), other(texts)
    assert torch.equal(a, b) and torch.equal(mask_a, mask_b)
    assert load_language_encoder() is encoder  # one load per process


def test_padding_mask_marks_each_texts_tokens(encoder):
    texts = [PLAIN, WALK, STAIRS, "Walk."]
    states, mask = encoder(texts)
    lengths = [len(encoder.tokens(t)) for t in texts]
    assert states.shape == (4, max(lengths), 384) and states.dtype == torch.float32
    assert mask.dtype == torch.bool and mask.sum(1).tolist() == lengths
    for i, n in enumerate(lengths):
        assert mask[i, :n].all() and not mask[i, n:].any()
        assert (states[i, n:] == 0).all()
        alone, _ = encoder([texts[i]])
        torch.testing.assert_close(states[i, :n], alone[0], atol=1e-5, rtol=1e-5)


def test_encoder_is_frozen(encoder):
    assert not any(p.requires_grad for p in encoder.parameters())
    encoder.train()
    assert not encoder.model.training  # dropout stays off
    states, _ = encoder([WALK])
    assert not states.requires_grad
    encoder.eval()


def test_different_distances_give_different_features(encoder):
    texts = [WALK, WALK.replace("1.35", "1.36"), WALK.replace("1.35", "2.35")]
    states, mask = encoder(texts)
    assert mask.all()  # same token count
    for i in range(3):
        for j in range(i + 1, 3):
            assert (states[i] - states[j]).abs().max() > 1e-2


def test_fingerprint_follows_the_bytes_of_the_model_files_and_the_tokens(tmp_path, monkeypatch):
    """A feature cache keyed on it goes stale exactly when the encoder's output could
    change: the model files' bytes (not where they lie), the added tokens, VERSION."""
    from wolfvla.policy.vla import language

    fingerprint = language_fingerprint()
    assert re.fullmatch("[0-9a-f]{16}", fingerprint) and language_fingerprint() == fingerprint
    uncached = language_fingerprint.__wrapped__  # the cached value stays the real encoder's
    for folder in ("a", "b"):  # stand-in model folders: the same small files in two places
        for name in language.MODEL_FILES:
            (tmp_path / folder / name).parent.mkdir(exist_ok=True)
            (tmp_path / folder / name).write_bytes(name.encode())
    monkeypatch.setattr(language, "model_path", lambda: tmp_path / "a")
    stand_in = uncached()
    assert stand_in != fingerprint
    monkeypatch.setattr(language, "model_path", lambda: tmp_path / "b")
    assert uncached() == stand_in  # same bytes elsewhere: same features
    (tmp_path / "b" / "vocab.txt").write_bytes(b"vocab.tx!")
    assert uncached() != stand_in
    monkeypatch.setattr(language, "model_path", lambda: tmp_path / "a")
    monkeypatch.setattr(language, "TAG_TOKENS", language.TAG_TOKENS[:2])
    assert uncached() != stand_in
    monkeypatch.setattr(language, "TAG_TOKENS", TAG_TOKENS)
    monkeypatch.setattr(language, "VERSION", language.VERSION + "-changed")
    assert uncached() != stand_in


def _expected(task, height) -> dict:
    """What the tags must carry, from the scene (the tags round to 0.01 m and 1 degree)."""
    x, y = task.scene.target.x, task.scene.target.y
    family = task.family
    out = {"height": height} if height is not None else {}
    if family in ("walk_forward", "squat"):
        out["distance"] = math.hypot(x, y)
    elif family in ("stairs_up", "stairs_up_down"):
        out["distance"] = task.params["distance"]
    elif family == "side_walk":
        out["lateral"] = y
    elif family == "turn":
        out["angle"] = math.atan2(y, x)
    else:
        out.update(distance=math.hypot(x, y), angle=math.atan2(y, x))
    return out


@pytest.mark.parametrize("family", list(PLACEMENTS))
def test_numeric_tag_values_parse_every_template_of_the_family(family):
    rng = np.random.default_rng(0)
    checked = 0
    for seed in range(6):
        task = sample_task(family, seed, distractors=0)
        height = height_value(task)
        for template in TEMPLATES[family] + (HEIGHT_TEMPLATES.get(family, []) if height is not None else []):
            text = render(template, task, height if "{height}" in template else None)
            for variant in (text, paraphrase(text, task, rng, "train"), paraphrase(text, task, rng, "eval")):
                # an eval paraphrase may re-render the task (with its height, without a distance)
                expected = _expected(task, height if "<HEIGHT>" in variant else None)
                if "<DIST>" not in variant:
                    expected = {k: v for k, v in expected.items() if k == "height"}
                values, present = numeric_tag_values(variant), numeric_tag_presence(variant)
                assert values.shape == (4,) and present.shape == (4,)
                for i, name in enumerate(NUMERIC_FIELDS):
                    if name in expected:
                        tol = math.radians(0.5) + 1e-4 if name == "angle" else 0.005 + 1e-9
                        assert present[i] and abs(values[i] - expected[name]) <= tol, (variant, name, values)
                    else:
                        assert not present[i] and values[i] == 0.0, (variant, name)
                checked += 1
    assert checked >= 3 * 6 * len(TEMPLATES[family])


def test_no_tag_gives_zeros():
    assert np.array_equal(numeric_tag_values(PLAIN), np.zeros(4))
    assert not numeric_tag_presence(PLAIN).any()


def test_fourier_features_shape_and_range():
    values = np.array([[1.35, 0.0, -math.pi, 0.9], [4.2, -1.5, math.pi / 2, 0.1], [0.4, 1.5, 0.0, 0.0]])
    features = fourier_features(values, n_frequencies=8)
    assert features.shape == (3, 4, 16)
    assert np.all(np.abs(features) <= 1.0)
    np.testing.assert_allclose(features[..., :8] ** 2 + features[..., 8:] ** 2, 1.0)
    # the lowest frequency is one-to-one over each field's range
    for scale in NUMERIC_SCALES:
        sweep = fourier_features(np.linspace(-scale, scale, 101), n_frequencies=1, scales=scale)
        assert np.all(np.diff(sweep[:, 0]) > 0)
    a, b = fourier_features(np.array([1.35]), scales=5.0), fourier_features(np.array([1.36]), scales=5.0)
    assert np.abs(a - b).max() > 1e-2


def test_numeric_tag_features_flag_absent_values():
    features = numeric_tag_features([WALK, PLAIN, STAIRS], n_frequencies=8)
    assert features.shape == (3, 4, numeric_feature_dim(8)) and features.dtype == torch.float32
    assert features[0, :, 0].tolist() == [1.0, 0.0, 0.0, 0.0]
    assert (features[1] == 0).all()
    assert features[2, :, 0].tolist() == [1.0, 0.0, 0.0, 1.0]
    assert (features[0, 1:] == 0).all()
    # the plain value follows the Fourier block's field: WALK's distance over its scale
    distance = numeric_tag_values(WALK)[0]
    assert features[0, 0, 1].item() == pytest.approx(distance / NUMERIC_SCALES[0], abs=1e-6) and distance > 0
