"""Map readers: MovingAI, ROS map_server YAML + images, bare images, .npy; malformed files."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from improved_astar.errors import MapFormatError
from improved_astar.maps.readers import load_map


def test_movingai_maps_load_untransposed(movingai):
    shapes = {p.name: load_map(p).shape for p in movingai.glob("*.map")}
    assert shapes["den312d.map"] == (81, 65)  # height 81 rows, width 65 columns
    assert shapes["random512-10-0.map"] == (512, 512)
    arena = load_map(movingai / "arena.map")
    rows = (movingai / "arena.map").read_text().splitlines()[4:]
    for y in (0, 7, 20, 48):
        for x in (0, 3, 13, 48):
            assert arena.occupancy[y, x] == (rows[y][x] in "@OTW")


def test_movingai_crlf_and_all_obstacle_chars(tmp_path):
    p = tmp_path / "m.map"
    p.write_bytes(b"type octile\r\nheight 2\r\nwidth 5\r\nmap\r\n.GS@O\r\nTW...\r\n")
    g = load_map(p)
    assert g.occupancy.tolist() == [[False, False, False, True, True],
                                    [True, True, False, False, False]]
    assert g.resolution == 1.0 and g.origin == (0.0, 0.0) and g.name == "m"


@pytest.mark.parametrize("body, line, words", [
    ("type octile\nheight 2\nwidth 3\nmap\n...\n.x.\n", 6, "unknown terrain"),
    ("type octile\nheight 2\nwidth 3\nmap\n...\n..\n", 6, "2 characters, expected 3"),
    ("type octile\nheight 3\nwidth 3\nmap\n...\n...\n", None, "expected 3 map rows"),
    ("type octile\nheight 1\nwidth 3\nmap\n...\n...\n", 6, "more than 1 map rows"),
    ("type octile\nheight two\nwidth 3\nmap\n...\n", None, "integers"),
    ("type octile\nwidth 3\nmap\n...\n", None, "no 'height'"),
    ("type tile\nheight 1\nwidth 3\nmap\n...\n", None, "only 'octile'"),
    ("type octile\nheight 1\nwidth 3\n...\n", 4, "unexpected header line"),
    ("type octile\nheight 0\nwidth 3\nmap\n", None, ">= 1"),
])
def test_malformed_movingai_maps(tmp_path, body, line, words):
    p = tmp_path / "bad.map"
    p.write_text(body)
    with pytest.raises(MapFormatError, match=words) as info:
        load_map(p)
    if line is not None:
        assert info.value.line == line
        assert f"bad.map:{line}:" in str(info.value)


def _write_ros(tmp_path, pixels: np.ndarray, **meta) -> object:
    Image.fromarray(pixels.astype(np.uint8)).save(tmp_path / "m.png")
    fields = {"image": "m.png", "resolution": 0.05, "origin": "[-1.0, 2.0, 0.0]"}
    fields.update(meta)
    (tmp_path / "m.yaml").write_text("".join(f"{k}: {v}\n" for k, v in fields.items()))
    return tmp_path / "m.yaml"


def test_ros_map_server_trinary_thresholds(tmp_path):
    # occupancy probability p = (255 - pixel) / 255: occupied if p > 0.65, free if p < 0.196
    px = np.array([[0, 89, 90, 204, 206, 255]])  # p = 1, .651, .647, .2, .192, 0
    y = _write_ros(tmp_path, px)
    assert load_map(y).occupancy.tolist() == [[True, True, True, True, False, False]]
    # unknown cells (between the thresholds) free when asked
    assert load_map(y, unknown_is_obstacle=False).occupancy.tolist() == [
        [True, True, False, False, False, False]]
    g = load_map(y)
    assert g.resolution == 0.05 and g.origin == (-1.0, 2.0)
    assert np.allclose(g.to_world([[0, 0], [6, 1]]), [[-1.0, 2.0], [-0.7, 2.05]])


def test_ros_negate_and_row_order(tmp_path):
    px = np.array([[255, 0], [0, 0]])  # top image row first
    y = _write_ros(tmp_path, px, negate=1)
    occ = load_map(y).occupancy  # negate: p = pixel / 255, white = occupied
    assert occ.tolist() == [[False, False], [True, False]]  # bottom image row is y = 0


def test_ros_scale_mode_and_colour_images(tmp_path):
    rgb = np.zeros((1, 3, 3), np.uint8)
    rgb[0, 1] = (255, 255, 255)
    rgb[0, 2] = (255, 0, 0)  # mean 85 -> p = 0.667 > 0.65: occupied
    Image.fromarray(rgb).save(tmp_path / "c.png")
    (tmp_path / "c.yaml").write_text("image: c.png\nresolution: 1\norigin: [0, 0, 0]\n"
                                     "mode: scale\n")
    assert load_map(tmp_path / "c.yaml").occupancy.tolist() == [[True, False, True]]


def test_ros_raw_mode(tmp_path):
    y = _write_ros(tmp_path, np.array([[0, 50, 100, 255]]), mode="raw")
    assert load_map(y).occupancy.tolist() == [[False, False, True, True]]


@pytest.mark.parametrize("meta, words", [
    ({"resolution": "-1"}, "resolution"),
    ({"resolution": "abc"}, "must be a number"),
    ({"origin": "[1]"}, "origin"),
    ({"origin": "[0, 0, 0.5]"}, "rotated"),
    ({"mode": "fancy"}, "mode"),
    ({"negate": "2"}, "negate"),
    ({"free_thresh": "0.9"}, "free_thresh"),
    ({"image": "missing.png"}, "not found"),
])
def test_ros_bad_metadata(tmp_path, meta, words):
    y = _write_ros(tmp_path, np.zeros((2, 2)), **meta)
    with pytest.raises(MapFormatError, match=words):
        load_map(y)


def test_ros_yaml_syntax_error_has_line(tmp_path):
    p = tmp_path / "m.yaml"
    p.write_text("image: m.png\nresolution: [1\norigin: [0, 0, 0]\n")
    with pytest.raises(MapFormatError, match="invalid YAML") as info:
        load_map(p)
    assert info.value.line is not None


def test_plain_images_and_npy(tmp_path):
    Image.fromarray(np.array([[0, 255], [255, 255]], np.uint8)).save(tmp_path / "a.pgm")
    assert load_map(tmp_path / "a.pgm").occupancy.tolist() == [[False, False], [True, False]]
    np.save(tmp_path / "a.npy", np.array([[0, 3], [0, 0]]))
    assert load_map(tmp_path / "a.npy").occupancy.tolist() == [[False, True], [False, False]]
    np.save(tmp_path / "nan.npy", np.array([[0.0, np.nan]]))
    with pytest.raises(MapFormatError, match="NaN"):
        load_map(tmp_path / "nan.npy")
    np.save(tmp_path / "flat.npy", np.zeros(4))
    with pytest.raises(MapFormatError, match="2-D"):
        load_map(tmp_path / "flat.npy")
    (tmp_path / "junk.png").write_bytes(b"not an image")
    with pytest.raises(MapFormatError, match="cannot read image"):
        load_map(tmp_path / "junk.png")


def test_missing_and_unknown_files(tmp_path):
    with pytest.raises(FileNotFoundError):
        load_map(tmp_path / "nope.map")
    (tmp_path / "m.txt").write_text("x")
    with pytest.raises(MapFormatError, match="unsupported"):
        load_map(tmp_path / "m.txt")
