"""The VLA's camera encoder: the wheel's weights load into our network, it sees a photo
the way ImageNet training did, the normalisation is the one the weights were trained with,
it agrees with the reference port, and frozen means frozen."""

from __future__ import annotations

import hashlib
import re

import numpy as np
import pytest
import torch
from matplotlib import cbook
from PIL import Image

from wolfvla.policy.vla import vision as V

IMAGENET_MEAN, IMAGENET_STD = (0.485, 0.456, 0.406), (0.229, 0.224, 0.225)
UNIFORM, SUIT, BOW_TIE, WINDSOR, GOWN, MORTARBOARD = 652, 834, 457, 906, 400, 667


@pytest.fixture(scope="module")
def net():
    return V.load_efficientnet_lite0()


@pytest.fixture(scope="module")
def photo():
    """Grace Hopper in navy uniform, whole frame resized to 224 x 224, [1, 3, H, W] in [0, 1]."""
    image = Image.open(cbook.get_sample_data("grace_hopper.jpg", asfileobj=False)).convert("RGB")
    pixels = np.array(image.resize((224, 224), Image.BILINEAR))
    return torch.from_numpy(pixels).permute(2, 0, 1)[None].float() / 255


def as_if_normalised(images, mean, std):
    """Images that, through the network's own normalisation, arrive as (images - mean) / std."""
    view = lambda v: torch.tensor(v).view(1, 3, 1, 1)
    return (images - view(mean)) / view(std) * view(V.STD_RGB) + view(V.MEAN_RGB)


def probs(net, images):
    with torch.no_grad():
        return net(images).softmax(-1)


def entropy(p):
    return -(p * p.clamp_min(1e-12).log()).sum(-1)


# -- weights and shapes -----------------------------------------------------------------------
def test_every_checkpoint_key_loads_and_the_size_is_lite0(net):
    state = torch.load(V.weights_path(), map_location="cpu", weights_only=True)
    assert set(state) == set(net.state_dict())  # normalisation buffers are not in the file
    assert all(torch.equal(state[k], v) for k, v in net.state_dict().items())
    assert sum(p.numel() for p in net.parameters()) == 4_652_008
    assert len(net._blocks) == 16 and not any("_se_" in k for k in state)


def test_a_mismatched_checkpoint_names_its_keys(monkeypatch):
    state = torch.load(V.weights_path(), map_location="cpu", weights_only=True)
    state.pop("_fc.bias")
    state["_blocks.0._se_reduce.weight"] = torch.zeros(8, 32, 1, 1)
    monkeypatch.setattr(V.torch, "load", lambda *a, **k: state)
    with pytest.raises(RuntimeError, match=r"missing \['_fc.bias'\].*unexpected \['_blocks.0._se_reduce"):
        V.load_efficientnet_lite0()


@pytest.mark.parametrize("size, grid", [((224, 224), (7, 7)), ((120, 160), (4, 5)), ((225, 97), (8, 4))])
def test_feature_map_is_1280_channels_at_a_32nd_of_the_image(net, size, grid):
    with torch.no_grad():
        features = net.forward_features(torch.rand(2, 3, *size))
    assert features.shape == (2, 1280, *grid)
    assert features.min() >= 0 and features.max() <= 6  # ReLU6


def test_bad_images_are_refused(net):
    for bad in (torch.rand(3, 224, 224), torch.rand(1, 4, 224, 224), torch.zeros(1, 3, 8, 8, dtype=torch.uint8)):
        with pytest.raises(ValueError, match="RGB images"):
            net.forward_features(bad)


# -- it sees ----------------------------------------------------------------------------------
def test_the_photo_is_a_military_uniform(net, photo):
    p = probs(net, photo)[0]
    assert p.argmax() == UNIFORM and p[UNIFORM] > 0.3  # measured 0.389
    assert {UNIFORM, SUIT, WINDSOR, BOW_TIE} <= set(p.topk(5).indices.tolist())


def test_the_weights_expect_tf_normalisation(net, photo):
    """The stem BatchNorm's running variance is the stem conv's output variance under the
    training preprocessing: ours matches it (measured 1.03x), ImageNet statistics feed
    ~(0.502 / 0.226)^2 = 5x too much (measured 5.1x). Dead channels (variance 0) skipped."""
    bn = net._bn0
    live = bn.running_var > 1e-3

    def variance_ratio(images):
        with torch.no_grad():
            stem = net._conv_stem((images - net.mean) / net.std)
        return (stem.var(dim=(0, 2, 3))[live] / bn.running_var[live]).log().median().exp().item()

    assert 0.8 < variance_ratio(photo) < 1.25
    assert variance_ratio(as_if_normalised(photo, IMAGENET_MEAN, IMAGENET_STD)) > 4
    state = torch.load(V.weights_path(), map_location="cpu", weights_only=True)
    assert all(v == 0 for k, v in state.items() if k.endswith("num_batches_tracked"))  # TF-trained


def test_top1_cannot_tell_the_normalisations_apart(net, photo):
    """Why the test above reads BatchNorm statistics: ImageNet statistics scale the input
    by 2.2x, which only sharpens the softmax: same top-1, lower entropy (3.19 against 3.55
    nats), and on centre crops even a higher p(uniform)."""
    ours, imagenet = probs(net, photo)[0], probs(net, as_if_normalised(photo, IMAGENET_MEAN, IMAGENET_STD))[0]
    assert ours.argmax() == imagenet.argmax() == UNIFORM
    assert entropy(imagenet) < entropy(ours)


# -- stable, and not by accident --------------------------------------------------------------
def test_noise_and_small_shifts_keep_the_class(net, photo):
    torch.manual_seed(0)
    noisy = (photo + 0.02 * torch.randn_like(photo)).clamp(0, 1)
    padded = torch.nn.functional.pad(photo, (2, 2, 2, 2), mode="replicate")
    shifted = [padded[..., 2 + dy:226 + dy, 2 + dx:226 + dx] for dy, dx in [(1, 0), (0, 2), (-2, -1), (2, 2)]]
    p = probs(net, torch.cat([noisy, *shifted]))
    assert (p.argmax(-1) == UNIFORM).all()


def test_a_random_twin_sees_nothing(net, photo):
    torch.manual_seed(0)
    twin = V.EfficientNetLite0().eval()
    with torch.no_grad():
        ours, theirs = net.forward_features(photo).flatten(), twin.forward_features(photo).flatten()
    assert torch.nn.functional.cosine_similarity(ours, theirs, dim=0) < 0.5
    p = probs(twin, photo)[0]
    assert entropy(p) > 0.95 * np.log(1000) and p.max() < 0.05


# -- the reference port -----------------------------------------------------------------------
def test_logits_match_the_reference_port(net, photo):
    reference = pytest.importorskip("efficientnet_lite_pytorch")
    ref = reference.EfficientNet.from_pretrained("efficientnet-lite0", weights_path=str(V.weights_path())).eval()
    torch.manual_seed(0)
    images = torch.cat([photo, torch.rand(2, 3, 224, 224)])  # its padding is fixed for 224
    with torch.no_grad():
        ours, theirs = net(images), ref((images - net.mean) / net.std)
    torch.testing.assert_close(ours, theirs, atol=1e-4, rtol=1e-4)


# -- frozen -----------------------------------------------------------------------------------
def test_frozen_means_no_grads_and_batchnorm_stays_in_eval(net, photo):
    assert not any(p.requires_grad for p in net.parameters())
    bns = [m for m in net.modules() if isinstance(m, torch.nn.BatchNorm2d)]
    assert len(bns) == 2 + 15 * 3 + 2 and not any(m.training for m in bns)
    parent = torch.nn.Sequential(net, torch.nn.Identity())
    before = net._bn0.running_mean.clone()
    parent.train()
    net(photo)  # would update running statistics if BatchNorm were training
    assert not any(m.training for m in bns) and torch.equal(net._bn0.running_mean, before)


def test_unfrozen_trains():
    net = V.load_efficientnet_lite0(frozen=False)
    assert all(p.requires_grad for p in net.parameters()) and not net.training
    assert net.train().training and net._bn0.training


# -- fingerprint ------------------------------------------------------------------------------
def test_fingerprint_follows_the_weights_and_version(monkeypatch, tmp_path):
    """It changes with the weights' bytes (not their path), VERSION and the normalisation."""
    fingerprint = V.vision_fingerprint()
    assert re.fullmatch("[0-9a-f]{16}", fingerprint) and V.vision_fingerprint() == fingerprint
    assert V._file_sha256(V.weights_path()) == hashlib.sha256(V.weights_path().read_bytes()).hexdigest()
    for name, text in (("a.pth", b"weights"), ("b.pth", b"weights"), ("c.pth", b"weightz")):
        (tmp_path / name).write_bytes(text)
    stand_ins = {}
    for name in ("a.pth", "b.pth", "c.pth"):
        monkeypatch.setattr(V, "weights_path", lambda name=name: tmp_path / name)
        stand_ins[name] = V.vision_fingerprint()
    assert stand_ins["a.pth"] == stand_ins["b.pth"] != stand_ins["c.pth"] and fingerprint not in stand_ins.values()
    monkeypatch.setattr(V, "STD_RGB", (0.229, 0.224, 0.225))  # ImageNet's, not the TF original's
    normalised_otherwise = V.vision_fingerprint()
    assert normalised_otherwise != stand_ins["c.pth"]
    monkeypatch.setattr(V, "VERSION", V.VERSION + "-changed")
    assert V.vision_fingerprint() != normalised_otherwise
