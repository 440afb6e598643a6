"""Map readers: MovingAI, ROS map_server YAML + images, bare images, .npy; malformed files,
and hostile ones (sizes that do not fit the file, YAML aliases, odd paths), built on the fly."""

from __future__ import annotations

import math
import os
import re

import numpy as np
import pytest
from PIL import Image

from improved_astar.errors import MapFormatError
from improved_astar.maps.readers import MAX_CELLS, MAX_YAML_BYTES, load_map
from tests.hostile import npy_bytes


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
    ({"mode": "fancy"}, "mode"),
    ({"negate": "2"}, "negate"),
    ({"free_thresh": "0.9"}, "free_thresh"),
    ({"image": "missing.png"}, "not found"),
    # every field's type is checked before use
    ({"image": "[m.png]"}, "'image' must be a non-empty string"),
    ({"image": '""'}, "'image' must be a non-empty string (the image file), got ''"),
    ({"resolution": "true"}, "'resolution' must be a number, got True"),
    ({"resolution": "1" + "0" * 400}, "'resolution' must be a number"),
    ({"resolution": "1" + "0" * 5000}, "invalid YAML"),
    ({"resolution": "1.0e+308"}, "1e+12 m"),
    ({"origin": "[0, 0, 0, 0]"}, "'origin' must be [x, y, yaw]"),
    ({"origin": "[true, 0, 0]"}, "'origin' must be [x, y, yaw] of numbers"),
])
def test_ros_bad_metadata(tmp_path, meta, words):
    y = _write_ros(tmp_path, np.zeros((2, 2)), **meta)
    with pytest.raises(MapFormatError, match=re.escape(words)) as info:
        load_map(y)
    assert str(info.value).startswith(str(y))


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


# -- map_server's reading of every image mode --------------------------------------------------
def _yaml_for(tmp_path, image: str, **meta) -> object:
    fields = {"image": image, "resolution": 1, "origin": "[0, 0, 0]"} | meta
    y = tmp_path / "m.yaml"
    y.write_text("".join(f"{k}: {v}\n" for k, v in fields.items()))
    return y


@pytest.mark.parametrize("kind", ["pgm", "png", "tif"])
def test_16_bit_images_scale_by_their_depth(tmp_path, kind):
    values = np.array([[10000, 32768, 65535]], np.uint16)
    if kind == "pgm":
        (tmp_path / "m.pgm").write_bytes(b"P5\n3 1\n65535\n" + values.astype(">u2").tobytes())
    else:
        Image.fromarray(values).save(tmp_path / f"m.{kind}")  # mode I;16
    # p = 1 - v / 65535 = 0.847, 0.500, 0: map_server says occupied, unknown, free
    for path in (_yaml_for(tmp_path, f"m.{kind}"), tmp_path / f"m.{kind}"):
        g = load_map(path)
        assert g.occupancy.tolist() == [[True, True, False]]
        assert g.cost.tolist() == [[100, -1, 0]]
        assert load_map(path, unknown_is_obstacle=False).occupancy.tolist() == [
            [True, False, False]]


def test_pgm_maxval_and_16_bit_raw_mode(tmp_path):
    # maxval 1000: shades 0.1, 0.5, 1.0 (PIL scales the samples to 0-65535)
    values = np.array([[100, 500, 1000]], ">u2")
    (tmp_path / "m.pgm").write_bytes(b"P5\n3 1\n1000\n" + values.tobytes())
    assert load_map(tmp_path / "m.pgm").cost.tolist() == [[100, -1, 0]]
    # raw mode reads round(255 * shade) as the occupancy percentage, as map_server does
    raw = np.array([[0, 12850, 25700, 65535]], np.uint16)  # -> 0, 50, 100, 255
    Image.fromarray(raw).save(tmp_path / "r.png")
    g = load_map(_yaml_for(tmp_path, "r.png", mode="raw"))
    assert g.cost.tolist() == [[0, 50, 100, -1]]
    assert g.occupancy.tolist() == [[False, False, True, True]]


def test_palette_images_read_as_their_colours(tmp_path):
    colours = np.array([[[0, 255, 0], [255, 255, 255], [0, 0, 0]]], np.uint8)
    Image.fromarray(colours).save(tmp_path / "rgb.png")
    Image.fromarray(colours).quantize(colors=3).save(tmp_path / "p.png")
    assert Image.open(tmp_path / "p.png").mode == "P"
    # green: the channel mean is 85, p = 0.667 > 0.65 (PIL's luma, 150, would say unknown)
    for name in ("rgb.png", "p.png"):
        g = load_map(_yaml_for(tmp_path, name), unknown_is_obstacle=False)
        assert g.occupancy.tolist() == [[True, False, True]], name
        assert g.cost.tolist() == [[100, 0, 100]], name


def test_alpha_follows_map_server(tmp_path):
    rgba = np.array([[[255, 255, 255, 0], [0, 0, 0, 0], [255, 255, 255, 255], [0, 0, 0, 255],
                      [128, 128, 128, 255]]], np.uint8)
    Image.fromarray(rgba).save(tmp_path / "a.png")
    # scale: a pixel that is not opaque is unknown; the others by their colour
    g = load_map(_yaml_for(tmp_path, "a.png", mode="scale"))
    assert g.cost.tolist() == [[-1, -1, 0, 100, 67]]
    assert g.occupancy.tolist() == [[True, True, False, True, True]]
    assert load_map(_yaml_for(tmp_path, "a.png", mode="scale"),
                    unknown_is_obstacle=False).occupancy.tolist() == [
        [False, False, False, True, False]]
    # trinary: map_server averages alpha in: (R + G + B + A) / 4 -> shades .75, 0, 1, .25, .63
    g = load_map(_yaml_for(tmp_path, "a.png"))
    assert g.cost.tolist() == [[-1, 100, 0, 100, -1]]
    # the same in grey + alpha (LA) and in a palette with a transparent entry
    Image.fromarray(rgba[..., [0, 3]]).save(tmp_path / "la.png")
    assert Image.open(tmp_path / "la.png").mode == "LA"
    assert load_map(_yaml_for(tmp_path, "la.png", mode="scale")).cost.tolist() == [
        [-1, -1, 0, 100, 67]]
    assert load_map(_yaml_for(tmp_path, "la.png")).cost.tolist() == [[-1, 100, 0, 100, -1]]
    pal = Image.fromarray(np.array([[0, 1, 2]], np.uint8), "P")
    pal.putpalette([255, 255, 255, 0, 0, 0, 128, 128, 128])
    pal.save(tmp_path / "pt.png", transparency=0)
    assert load_map(_yaml_for(tmp_path, "pt.png", mode="scale")).cost.tolist() == [[-1, 100, 67]]


def test_grey_modes_agree_and_others_are_refused(tmp_path):
    grey = np.array([[0, 100, 150, 230, 255]], np.uint8)  # p = 1, .61, .41, .10, 0
    expected = [[100, -1, -1, 0, 0]]
    Image.fromarray(grey).save(tmp_path / "l.png")
    Image.fromarray(np.repeat(grey[..., None], 3, axis=2)).save(tmp_path / "rgb.png")
    Image.fromarray(grey).convert("P").save(tmp_path / "p.png")
    Image.fromarray(grey.astype(np.uint16) * 257).save(tmp_path / "i16.tif")
    (tmp_path / "i.pgm").write_bytes(b"P5 5 1 65535 " + (grey.astype(">u2") * 257).tobytes())
    assert [Image.open(tmp_path / n).mode for n in ("p.png", "i16.tif", "i.pgm")] == [
        "P", "I;16", "I"]
    for name in ("l.png", "rgb.png", "p.png", "i16.tif", "i.pgm"):
        assert load_map(_yaml_for(tmp_path, name)).cost.tolist() == expected, name
    Image.fromarray(grey.astype(np.float32)).save(tmp_path / "f.tif")  # mode F
    with pytest.raises(MapFormatError, match="mode 'F' is not supported"):
        load_map(_yaml_for(tmp_path, "f.tif"))
    Image.fromarray(grey.astype(np.int32)).save(tmp_path / "s.tif")  # signed 32-bit I
    with pytest.raises(MapFormatError, match="signed TIFF samples are not supported"):
        load_map(_yaml_for(tmp_path, "s.tif"))


def test_scale_mode_keeps_the_costs(tmp_path):
    grey = np.array([[0, 100, 128, 180, 230, 255]], np.uint8)
    y = _write_ros(tmp_path, grey, mode="scale")
    p = 1 - grey / 255
    between = [round((v - 0.196) / (0.65 - 0.196) * 100) for v in p[0, 1:4]]
    assert between == [91, 67, 22]  # map_server's rint((p - free) / (occupied - free) * 100)
    g = load_map(y)
    assert g.cost.tolist() == [[100, 91, 67, 22, 0, 0]]
    assert g.cost.dtype == np.int8 and not g.cost.flags.writeable
    # the binary map is as before: in-between cells are unknown
    assert g.occupancy.tolist() == [[True, True, True, True, False, False]]
    assert load_map(y, unknown_is_obstacle=False).occupancy.tolist() == [
        [True, False, False, False, False, False]]


def test_rotated_origins_rotate_the_world(tmp_path):
    # nav2's own test map: origin [2.0, 3.0, 1.0], 0.1 m cells
    y = _write_ros(tmp_path, np.full((4, 10), 255), resolution=0.1, origin="[2.0, 3.0, 1.0]")
    g = load_map(y)
    assert g.yaw == 1.0 and g.origin == (2.0, 3.0)
    c, s = math.cos(1.0), math.sin(1.0)
    np.testing.assert_allclose(g.to_world([[0, 0], [10, 0], [0, 10]]),
                               [[2.0, 3.0], [2.0 + c, 3.0 + s], [2.0 - s, 3.0 + c]])


# -- sizes declared against the file and the limit ---------------------------------------------
@pytest.mark.parametrize("content, words", [
    (b"", "not a readable .npy"),
    (npy_bytes((10**8, 10**8)), f"limit of {MAX_CELLS:,} cells"),
    (npy_bytes((1, 10**12)), f"limit of {MAX_CELLS:,} cells"),
    (npy_bytes((100, 100)) + bytes(10), "10,000 bytes of data) but the file holds 10"),
    (npy_bytes((2, 2), "<U1") + bytes(16), "boolean, integer or float"),
    (npy_bytes((1, 1), "<c16") + bytes(16), "boolean, integer or float"),
])
def test_npy_headers_are_checked_before_allocating(tmp_path, content, words):
    (tmp_path / "m.npy").write_bytes(content)
    with pytest.raises(MapFormatError, match=re.escape(words)) as info:
        load_map(tmp_path / "m.npy")
    assert str(info.value).startswith(f"{tmp_path / 'm.npy'}: ")


def test_movingai_and_pgm_headers_are_checked_before_allocating(tmp_path):
    (tmp_path / "w.map").write_text("type octile\nheight 1\nwidth 1000000000000\nmap\n...\n")
    with pytest.raises(MapFormatError, match=f"1000000000000 x 1 = .* limit of {MAX_CELLS:,}"):
        load_map(tmp_path / "w.map")
    (tmp_path / "big.pgm").write_bytes(b"P5\n100000000 100000000\n255\n" + bytes(16))
    with pytest.raises(MapFormatError, match=f"more than the limit of {MAX_CELLS:,} cells"):
        load_map(tmp_path / "big.pgm")
    (tmp_path / "short.pgm").write_bytes(b"P5\n8000 8000\n255\n" + bytes(10))
    with pytest.raises(MapFormatError, match="at least 64,000,000 bytes, but the file has 27"):
        load_map(tmp_path / "short.pgm")


# -- map YAML: no aliases, every field's type checked ------------------------------------------
@pytest.mark.parametrize("key, value", [
    ("image", "m.png"), ("mode", "trinary"), ("resolution", "0.05"), ("origin", "[0, 0, 0]")])
def test_yaml_aliases_are_refused(tmp_path, key, value):
    y = _write_ros(tmp_path, np.zeros((2, 2)))
    text = y.read_text().replace(f"{key}:", "unused:") if key != "mode" else y.read_text()
    y.write_text(f"anchor: &a {value}\n{text}{key}: *a\n")
    with pytest.raises(MapFormatError, match="aliases") as info:
        load_map(y)
    assert info.value.line == text.count("\n") + 2


def test_binary_large_and_deep_yaml(tmp_path):
    y = tmp_path / "m.yaml"
    y.write_bytes(b"image: m.png\n\xff\xfe\x00\x81")
    with pytest.raises(MapFormatError, match=r"m\.yaml: not a UTF-8 text file"):
        load_map(y)
    y.write_bytes(b"image: " + b"[" * 20000 + b"]" * 20000 + b"\n")
    with pytest.raises(MapFormatError, match=r"m\.yaml: invalid YAML \(nested too deeply\)"):
        load_map(y)
    _write_ros(tmp_path, np.zeros((2, 2)))
    y.write_text(y.read_text() + "#" * MAX_YAML_BYTES + "\n")
    with pytest.raises(MapFormatError, match=f"more than the {MAX_YAML_BYTES:,}"):
        load_map(y)


# -- paths that are not plain files ----------------------------------------------------------
def test_odd_map_paths(tmp_path):
    long = tmp_path / ("x" * 300 + ".map")
    with pytest.raises(MapFormatError, match="cannot be opened .*name too long"):
        load_map(long)
    (tmp_path / "d.map").mkdir()
    with pytest.raises(MapFormatError, match=r"d\.map: map file is a directory"):
        load_map(tmp_path / "d.map")
    os.mkfifo(tmp_path / "f.yaml")
    with pytest.raises(MapFormatError, match=r"f\.yaml: map file is a named pipe"):
        load_map(tmp_path / "f.yaml")  # refused without opening it: nothing blocks


@pytest.mark.parametrize("make, words", [
    (lambda d: None, "image '{d}/x.pgm' not found"),
    (lambda d: (d / "x.pgm").mkdir(), "image '{d}/x.pgm' is a directory"),
    (lambda d: os.mkfifo(d / "x.pgm"), "image '{d}/x.pgm' is a named pipe"),
])
def test_odd_image_paths_name_the_yaml(tmp_path, make, words):
    make(tmp_path)
    y = _yaml_for(tmp_path, "x.pgm")
    with pytest.raises(MapFormatError, match=re.escape(f"{y}:1: " + words.format(d=tmp_path))):
        load_map(y)
    y = _yaml_for(tmp_path, "x" * 300 + ".pgm")
    with pytest.raises(MapFormatError, match=r"m\.yaml:1: image .* cannot be opened"):
        load_map(y)
