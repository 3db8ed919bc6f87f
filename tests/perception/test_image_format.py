import numpy as np
import pytest

from goalie.perception.image_format import rgb_to_yuyv, yuyv_to_rgb


def test_round_trip_keeps_flat_colours_and_halves_chroma_resolution() -> None:
    rng = np.random.default_rng(3)
    # Flat 2-pixel blocks survive chroma subsampling up to rounding.
    blocks = rng.integers(30, 220, size=(24, 16, 1, 3), dtype=np.uint8)
    rgb = np.repeat(blocks, 2, axis=2).reshape(24, 32, 3)
    back = yuyv_to_rgb(rgb_to_yuyv(rgb))
    assert back.shape == rgb.shape
    assert np.abs(back.astype(int) - rgb.astype(int)).max() <= 3
    # A colour edge inside a pixel pair bleeds: chroma is shared by the pair, luma is not.
    edge = np.zeros((2, 2, 3), np.uint8)
    edge[:, 0] = (255, 0, 0)
    edge[:, 1] = (0, 0, 255)
    packed = rgb_to_yuyv(edge)
    assert packed.shape == (2, 2, 2)
    assert packed[0, 0, 0] != packed[0, 1, 0]  # two lumas
    out = yuyv_to_rgb(packed)
    assert abs(int(out[0, 0, 0]) - int(out[0, 1, 0])) < 255


def test_packing_is_bt601_video_range_with_chroma_averaged_over_each_pair() -> None:
    rgb = np.zeros((1, 4, 3), np.uint8)
    rgb[0, 0], rgb[0, 1] = (255, 255, 255), (0, 0, 0)  # a grey pair: chroma stays neutral
    rgb[0, 2], rgb[0, 3] = (255, 0, 0), (255, 0, 0)  # a red pair
    y0, u, y1, v = rgb_to_yuyv(rgb)[0, :2].reshape(-1)
    assert (y0, y1) == (235, 16) and abs(int(u) - 128) <= 1 and abs(int(v) - 128) <= 1
    y0, u, y1, v = rgb_to_yuyv(rgb)[0, 2:].reshape(-1)
    # BT.601: Y = 16 + 0.257 R, U = 128 - 0.148 R, V = 128 + 0.439 R for pure red.
    assert abs(int(y0) - 82) <= 1 and abs(int(u) - 90) <= 1 and abs(int(v) - 240) <= 1


def test_odd_widths_and_wrong_layouts_are_refused() -> None:
    with pytest.raises(ValueError, match="even W"):
        rgb_to_yuyv(np.zeros((4, 5, 3), np.uint8))
    with pytest.raises(ValueError, match="uint8"):
        rgb_to_yuyv(np.zeros((4, 4, 3), np.float32))
    with pytest.raises(ValueError, match="H x W x 2"):
        yuyv_to_rgb(np.zeros((4, 4, 3), np.uint8))
