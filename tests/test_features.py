"""Tests of the Make3D-like colour features (rliac.perception.features)."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from rliac.errors import ConfigError, DataError
from rliac.perception import features as F
from rliac.perception.features import (
    FEATURE_COUNT,
    FeatureExtractor,
    FeatureInputError,
    FeatureParams,
    extract_features,
    feature_names,
    feature_shape,
    reference_features,
    resize_nearest,
    scaled_offsets,
    superpixels,
    to_feature_image,
)


def scene(seed: int, h: int = 480, w: int = 640) -> np.ndarray:
    """Coloured rectangles and a disc on a smooth textured background, ``(h, w, 3) uint8``."""
    rng = np.random.default_rng(seed)
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float64)
    img = np.empty((h, w, 3))
    for c in range(3):
        fx, fy, ph = rng.uniform(0.005, 0.05), rng.uniform(0.005, 0.05), rng.uniform(0, 6)
        img[..., c] = 110 + 40 * np.sin(fx * xx + ph) * np.cos(fy * yy)
    for _ in range(6):
        y0, x0 = rng.integers(0, h - h // 5), rng.integers(0, w - w // 5)
        dy, dx = rng.integers(h // 12, h // 4), rng.integers(w // 12, w // 4)
        img[y0 : y0 + dy, x0 : x0 + dx] = rng.uniform(0, 255, 3)
    cy, cx, r = h * 0.6, w * 0.3, min(h, w) * 0.12
    img[(yy - cy) ** 2 + (xx - cx) ** 2 < r * r] = rng.uniform(0, 255, 3)
    img += rng.normal(0, 4, img.shape)
    return np.clip(np.rint(img), 0, 255).astype(np.uint8)


def noise(seed: int, h: int = 480, w: int = 640, blur: float = 0.0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    img = rng.integers(0, 256, (h, w, 3), dtype=np.uint8)
    if blur:
        img = cv2.GaussianBlur(img, (0, 0), blur)
    return img


@pytest.fixture(scope="module")
def frame() -> np.ndarray:
    return scene(0)


@pytest.fixture(scope="module")
def extractor() -> FeatureExtractor:
    return FeatureExtractor()


# --------------------------------------------------------------------------- layout


def test_shape_dtype(frame, extractor):
    f = extractor(frame)
    assert f.dtype == np.uint8
    assert f.shape == (240, 320, 39) == feature_shape(480, 640, FeatureParams()) + (39,)
    assert FEATURE_COUNT == 39 == F.feature_count()
    assert f.flags.c_contiguous


def test_feature_shape_rounding():
    p = FeatureParams()
    assert feature_shape(480, 640, p) == (240, 320)
    assert feature_shape(333, 517, p) == (206, 320)  # 206.1
    assert feature_shape(3, 640, p) == (2, 320)  # 1.5 rounds up
    assert feature_shape(1, 10000, p) == (1, 320)  # at least one row
    assert feature_shape(480, 640, FeatureParams(width=160)) == (120, 160)
    odd = scene(3, 333, 517)
    assert extract_features(odd).shape == (206, 320, 39)
    with pytest.raises(FeatureInputError):
        feature_shape(0, 640, p)


def test_feature_names():
    names = feature_names()
    assert len(names) == 39 == len(set(names))
    assert names[:6] == ["L", "a", "b", "L_left_25", "a_left_25", "b_left_25"]
    assert names[6:15] == [
        "L_right_25",
        "a_right_25",
        "b_right_25",
        "L_up_25",
        "a_up_25",
        "b_up_25",
        "L_down_25",
        "a_down_25",
        "b_down_25",
    ]
    assert names[15] == "L_left_50" and names[27] == "L_left_100" and names[-1] == "b_down_100"
    assert feature_names(FeatureParams(colour_space="rgb"))[:4] == ["R", "G", "B", "R_left_25"]
    assert feature_names(FeatureParams(colour_space="ycrcb"))[:3] == ["Y", "Cr", "Cb"]
    # names keep the nominal (320 px) offsets at other widths
    assert feature_names(FeatureParams(width=160)) == names
    assert len(feature_names(FeatureParams(offsets_px=(10, 20)))) == 27


# --------------------------------------------------------------------------- content


def test_own_colour_is_superpixel_mean(frame, extractor):
    f = extractor(frame)
    labels = extractor.labels(frame)
    image = to_feature_image(frame)
    assert labels.shape == (240, 320) and labels.dtype == np.int32
    # the Lab conversion of the downscaled image, made directly
    small = cv2.resize(frame, (320, 240), interpolation=cv2.INTER_AREA)
    np.testing.assert_array_equal(image, cv2.cvtColor(small, cv2.COLOR_RGB2Lab))
    ids = np.unique(labels)
    assert 200 <= len(ids) <= 350
    for lab in ids:
        mask = labels == lab
        own = f[mask][:, :3]
        assert (own == own[0]).all(), f"superpixel {lab} is not constant"
        expected = np.floor(image[mask].astype(np.float64).mean(axis=0) + 0.5)
        np.testing.assert_array_equal(own[0], expected)


def _check_offsets(f: np.ndarray, offsets: tuple[int, ...], points) -> None:
    h, w = f.shape[:2]
    own = f[..., :3]
    for y, x in points:
        for s, d in enumerate(offsets):
            k = 3 + 12 * s
            sources = [
                (y, max(x - d, 0)),
                (y, min(x + d, w - 1)),
                (max(y - d, 0), x),
                (min(y + d, h - 1), x),
            ]
            for j, (sy, sx) in enumerate(sources):
                got = f[y, x, k + 3 * j : k + 3 * j + 3]
                np.testing.assert_array_equal(got, own[sy, sx], err_msg=f"{(y, x, d, j)}")


@pytest.mark.parametrize("width", [320, 160])
def test_offset_channels(width):
    p = FeatureParams(width=width)
    f = extract_features(scene(1), p)
    h, w = f.shape[:2]
    offsets = scaled_offsets(p)
    rng = np.random.default_rng(5)
    ys, xs = rng.integers(0, h, 40), rng.integers(0, w, 40)
    points = [(int(y), int(x)) for y, x in zip(ys, xs, strict=True)]
    points += [(0, 0), (0, w - 1), (h - 1, 0), (h - 1, w - 1), (h // 2, 0), (0, w // 2)]
    points += [(h // 2, w - 1), (h - 1, w // 2)]
    for d in offsets:  # on both sides of each clamping limit
        points += [(h // 2, d - 1), (h // 2, d), (h // 2, w - d - 1), (h // 2, w - d)]
        points += [(min(d - 1, h - 1), w // 3), (min(d, h - 1), w // 3)]
        points += [(max(h - d - 1, 0), w // 3), (max(h - d, 0), w // 3)]
    _check_offsets(f, offsets, points)
    # whole border rows / columns: the clamped neighbour is the border itself
    own = f[..., :3]
    for s in range(len(offsets)):
        k = 3 + 12 * s
        np.testing.assert_array_equal(f[:, 0, k : k + 3], own[:, 0])  # left of column 0
        np.testing.assert_array_equal(f[:, -1, k + 3 : k + 6], own[:, -1])  # right of last
        np.testing.assert_array_equal(f[0, :, k + 6 : k + 9], own[0])  # up of row 0
        np.testing.assert_array_equal(f[-1, :, k + 9 : k + 12], own[-1])  # down of last row


def test_offset_scaling():
    assert scaled_offsets(FeatureParams()) == (25, 50, 100)
    assert scaled_offsets(FeatureParams(width=160)) == (13, 25, 50)  # 12.5 rounds up
    assert scaled_offsets(FeatureParams(width=640)) == (50, 100, 200)
    assert scaled_offsets(FeatureParams(width=8)) == (1, 1, 3)  # at least 1 px
    # a vertical step edge: the "left 13" channel at width 160 switches 13 px after it
    img = np.zeros((240, 320, 3), np.uint8)
    img[:, 160:] = 255
    p = FeatureParams(width=160, method="grid", superpixels=4, colour_space="rgb")
    f = extract_features(img, p)
    row = f[30, :, 3]  # R channel of the left neighbour at the first scale
    assert (row[: 80 + 13] == 0).all() and (row[80 + 13 :] == 255).all()


def test_uniform_image():
    img = np.full((480, 640, 3), (200, 30, 90), np.uint8)
    for method in ("seeds", "grid"):
        f = extract_features(img, FeatureParams(method=method))
        assert (f == f[0, 0]).all()
        assert (f[0, 0].reshape(13, 3) == f[0, 0, :3]).all()
    lab = cv2.cvtColor(img[:1, :1], cv2.COLOR_RGB2Lab)[0, 0]
    np.testing.assert_array_equal(f[0, 0, :3], lab)


@pytest.mark.parametrize(
    "params",
    [
        FeatureParams(),
        FeatureParams(width=160, colour_space="rgb"),
        FeatureParams(width=200, colour_space="ycrcb", seeds_levels=4, seeds_iterations=2),
        FeatureParams(method="grid"),
        FeatureParams(width=96, superpixels=40, offsets_px=(7, 300)),
    ],
)
def test_fast_equals_reference(params):
    ext = FeatureExtractor(params)
    for img in (noise(1), scene(4), noise(3, 300, 457, blur=1.5)):
        np.testing.assert_array_equal(ext(img), reference_features(img, params))


def test_determinism(extractor):
    a, b = scene(10), noise(11, blur=2)
    fa = extractor(a)
    fa_copy = fa.copy()
    fb = extractor(b)
    fc = extractor(scene(12, 240, 320))  # another input size, same extractor
    assert fc.shape == (240, 320, 39)
    np.testing.assert_array_equal(extractor(a), fa)
    np.testing.assert_array_equal(fa, fa_copy)
    np.testing.assert_array_equal(FeatureExtractor()(b), fb)
    np.testing.assert_array_equal(extract_features(a), fa)
    labels = superpixels(cv2.resize(a, (320, 240), interpolation=cv2.INTER_AREA))
    np.testing.assert_array_equal(labels, extractor.labels(a))


def test_grid_method():
    p = FeatureParams(method="grid")
    labels = superpixels(scene(2, 240, 320), p)
    assert labels.dtype == np.int32 and labels.shape == (240, 320)
    assert 330 <= len(np.unique(labels)) <= 370
    # independent of content
    np.testing.assert_array_equal(labels, superpixels(noise(2, 240, 320), p))


def test_seeds_grid_matches_opencv():
    cases = [(240, 320, 350, 3), (240, 320, 350, 4), (120, 160, 350, 4), (61, 96, 40, 2)]
    for h, w, n, lv in cases:
        p = FeatureParams(superpixels=n, seeds_levels=lv)
        _, rows, cols = F.seeds_grid(h, w, p)
        s = cv2.ximgproc.createSuperpixelSEEDS(w, h, 3, n, lv, 2, 5, False)
        s.iterate(noise(0, h, w), 1)
        assert s.getNumberOfSuperpixels() == rows * cols
        assert s.getLabels().max() < rows * cols


# --------------------------------------------------------------------------- resizing


def test_resize_nearest():
    a = np.arange(16).reshape(4, 4)
    np.testing.assert_array_equal(resize_nearest(a, (2, 2)), [[5, 7], [13, 15]])
    np.testing.assert_array_equal(resize_nearest(a[:2, :2], (4, 4))[:, 0], [0, 0, 4, 4])
    np.testing.assert_array_equal(resize_nearest(a, (4, 4)), a)
    rgb = scene(0, 48, 64)
    small = resize_nearest(rgb, (12, 16))
    assert small.shape == (12, 16, 3) and small.dtype == np.uint8
    np.testing.assert_array_equal(small, rgb[2::4, 2::4])
    mask = np.zeros((480, 640), bool)
    mask[100:200, 300:420] = True
    m = resize_nearest(mask, (12, 12))
    assert m.dtype == bool and m.shape == (12, 12)
    # sampled rows 20 + 40 i: 100, 140, 180 (i = 2..4); columns 26.7 (2 j + 1): 346, 400
    assert m.sum() == 6 and m[2:5, 6:8].all()
    for bad in [(0, 3), (3,), "ab"]:
        with pytest.raises(FeatureInputError):
            resize_nearest(a, bad)
    with pytest.raises(FeatureInputError):
        resize_nearest(np.zeros(5), (2, 2))


# --------------------------------------------------------------------------- errors


@pytest.mark.parametrize(
    ("image", "message"),
    [
        (np.zeros((48, 64, 3), np.float32), "uint8"),
        (np.zeros((48, 64), np.uint8), r"\(H, W, 3\)"),
        (np.zeros((48, 64, 4), np.uint8), r"\(H, W, 3\)"),
        (np.zeros((0, 64, 3), np.uint8), "empty"),
        ([[[0, 0, 0]]], "numpy array"),
    ],
)
def test_bad_input(image, message):
    with pytest.raises(FeatureInputError, match=message) as info:
        extract_features(image)
    assert isinstance(info.value, DataError) and isinstance(info.value, ValueError)


def test_too_small_for_seeds():
    p = FeatureParams(width=8)
    with pytest.raises(FeatureInputError, match="too small for SEEDS"):
        extract_features(np.zeros((6, 8, 3), np.uint8), p)
    # the grid method copes with it
    f = extract_features(scene(0, 6, 8), FeatureParams(width=8, method="grid"))
    assert f.shape == (6, 8, 39)


def test_from_config():
    assert FeatureParams.from_config({}) == FeatureParams()
    p = FeatureParams.from_config({"width": 160, "offsets_px": [10, 20, 40], "method": "grid"})
    assert p.width == 160 and p.offsets_px == (10, 20, 40) and p.method == "grid"
    hash(p)
    with pytest.raises(ConfigError, match=r"^config: unknown key 'features\.bogus' \(allowed here"):
        FeatureParams.from_config({"width": 320, "bogus": 1})
    with pytest.raises(ConfigError, match="^config: invalid value for 'features': expected a map"):
        FeatureParams.from_config([320])
    # a whole number from YAML or JSON is an integer (rliac.config.section_values)
    assert FeatureParams.from_config({"width": 320.0}).width == 320
    for key, value in [
        ("width", 0),
        ("width", 320.5),
        ("width", True),
        ("offsets_px", []),
        ("offsets_px", [25, -1]),
        ("offsets_px", [25, 25]),
        ("colour_space", "hsv"),
        ("method", "slic"),
        ("method", ["seeds"]),
        ("seeds_prior", 9),
    ]:
        with pytest.raises(ConfigError, match=rf"features\.{key}"):
            FeatureParams.from_config({key: value})
