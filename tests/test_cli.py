"""The improved-astar console script."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from improved_astar.cli import main
from tests.conftest import PAPER_MAPS
from tests.hostile import npy_bytes, png_bytes
from tests.reference import dense_free


def test_cli_plan_smooth_option(capsys, tmp_path):
    import json

    from improved_astar.cli import main

    maps = Path(__file__).resolve().parents[1] / "examples" / "maps"
    args = ["plan", str(maps / "random20.yaml"), "--start", "0", "0", "--goal", "19", "19"]
    assert main(args + ["--smooth", "reduceVertices,rk4", "--json",
                        "--plot", str(tmp_path / "p.png")]) == 0
    payload = json.loads(capsys.readouterr().out)
    (entry,) = payload["smoothed"]
    assert entry["label"].endswith("+ reduceVertices+rk4")
    pts = np.array(entry["points"])
    from improved_astar.maps import load_map

    assert len(pts) > 2 and dense_free(pts, load_map(maps / "random20.yaml"))
    assert entry["length"] <= payload["results"][0]["length"]
    assert (tmp_path / "p.png").stat().st_size > 0
    with pytest.raises(SystemExit):
        main(args + ["--smooth", "rk4,nope"])
    assert "valid: reduceVertices" in capsys.readouterr().err


MAP = str(PAPER_MAPS / "random20.yaml")


def test_plan_prints_metrics_and_plots(tmp_path, capsys):
    out = tmp_path / "fig.png"
    rc = main(["plan", MAP, "--start", "0", "0", "--goal", "19", "19",
               "--method", "astar", "improved", "--plot", str(out)])
    text = capsys.readouterr().out
    assert rc == 0
    assert "basic A*" in text and "improved (exact, k=2)" in text and "inflect" in text
    assert out.stat().st_size > 5000 and out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_plan_json(capsys):
    rc = main(["plan", MAP, "--start", "0", "0", "--goal", "19", "19", "--method", "astar",
               "--json"])
    data = json.loads(capsys.readouterr().out)
    assert rc == 0
    (res,) = data["results"]
    assert res["found"] and abs(res["length"] - 29.2132) < 1e-3
    assert res["cells"][0] == [0, 0] and res["cells"][-1] == [19, 19]


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "improved_astar.cli", *args],
                          capture_output=True, text=True, timeout=120)


@pytest.mark.slow
def test_errors_are_one_line_without_traceback(tmp_path):
    bad = tmp_path / "bad.map"
    bad.write_text("type octile\nheight 1\nwidth 2\nmap\n.x\n")
    cases = [
        ["plan", str(bad), "--start", "0", "0", "--goal", "1", "0"],
        ["plan", str(tmp_path / "missing.map"), "--start", "0", "0", "--goal", "1", "0"],
        ["plan", MAP, "--start", "0", "0", "--goal", "25", "3"],
        ["plan", MAP, "--start", "0", "0", "--goal", "19", "19", "--k", "-2"],
        ["plan", MAP, "--start", "0", "0", "--goal", "19", "19", "--k", "nan"],
    ]
    for args in cases:
        r = run_cli(*args)
        assert r.returncode == 2, (args, r.stderr)
        assert "Traceback" not in r.stderr
        lines = r.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("improved-astar: error: ")
        assert r.stdout == ""
    assert "bad.map:5:" in run_cli(*cases[0]).stderr


def test_unreachable_goal_exits_1(tmp_path):
    m = tmp_path / "split.map"
    m.write_text("type octile\nheight 2\nwidth 3\nmap\n.@.\n.@.\n")
    r = run_cli("plan", str(m), "--start", "0", "0", "--goal", "2", "1")
    assert r.returncode == 1 and "no path" in r.stdout and r.stderr == ""


def test_demo_runs_on_the_paper_maps(tmp_path):
    r = run_cli("demo", "--out", str(tmp_path), "--statistics-maps", "4")
    assert r.returncode == 0, r.stderr
    assert r.stderr == ""
    for name in ("single_obstacle", "narrow_channel", "random20", "random30"):
        assert name in r.stdout and (tmp_path / f"{name}.png").is_file()
    # it ends with the k sweep over random maps, alone and beside the four maps
    assert "The k sweep over 4 random 20 x 20 maps per density" in r.stdout
    assert r.stdout.rstrip().endswith("overview.png")
    for name in ("ksweep_random.png", "overview.png"):
        assert (tmp_path / name).stat().st_size > 50_000
    bad = run_cli("demo", "--out", str(tmp_path), "--statistics-maps", "-1")
    assert bad.returncode == 2 and "--statistics-maps must be >= 0" in bad.stderr


def test_demo_statistics_are_the_searches_on_the_reproductions_maps():
    """Every mean of the demo's figure is plan() on the harness's random maps (seeds 1..N)."""
    from improved_astar.bench.problems import random_map
    from improved_astar.cli import demo_statistics
    from improved_astar.metrics import inflection_points
    from improved_astar.search.plan import plan

    stats = demo_statistics(3)
    assert sorted(stats) == ["0.2", "0.3"]
    assert len(stats["0.3"]) == 14  # both baselines, 6 k x 2 modes
    for dens, name, kwargs in (("0.3", "textbook", dict(method="textbook")),
                               ("0.2", "improved_k2_exact", dict(method="improved", k=2.0)),
                               ("0.3", "improved_k5_paper", dict(method="improved", k=5.0,
                                                                 mode="paper"))):
        # the planners' files name the Euclidean heuristic (eq. 2) for all three
        runs = [plan(random_map(20, 20, float(dens), seed), (0, 0), (19, 19),
                     heuristic="euclidean", **kwargs) for seed in (1, 2, 3)]
        entry = stats[dens][name]
        assert entry["maps"] == 3
        assert entry["length"][0] == pytest.approx(np.mean([r.length for r in runs]))
        assert entry["inflection_points"][0] == pytest.approx(
            np.mean([inflection_points(r.path) for r in runs]))


def test_only_the_users_errors_are_one_line(monkeypatch, capsys):
    # The user's input: one line, exit 2 (a PlanningError from the search here) ...
    assert main(["plan", MAP, "--start", "0", "0", "--goal", "6", "0"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "goal (6, 0) is on an obstacle" in err
    # ... while a bug inside the library is not dressed up as a user error: it propagates.
    from improved_astar import cli

    def broken(*args, **kwargs):
        raise ValueError("an internal bug")

    monkeypatch.setattr(cli, "plan", broken)
    with pytest.raises(ValueError, match="an internal bug"):
        main(["plan", MAP, "--start", "0", "0", "--goal", "19", "19"])


def test_running_out_of_memory_is_one_line(monkeypatch, capsys):
    from improved_astar import cli

    def huge(*args, **kwargs):
        raise MemoryError("Unable to allocate 5.00 GiB for an array with shape (671088640,)")

    monkeypatch.setattr(cli, "plan", huge)
    assert main(["plan", MAP, "--start", "0", "0", "--goal", "19", "19"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "out of memory (Unable to allocate 5.00 GiB" in err


def test_the_options_offered_are_the_searchs_own():
    from improved_astar.cli import build_parser
    from improved_astar.search.options import Diagonal, Heuristic, Method, Mode, SearchOptions

    plan_parser = build_parser()._subparsers._group_actions[0].choices["plan"]
    actions = {a.dest: a for a in plan_parser._actions}
    for dest, kind in (("method", Method), ("mode", Mode), ("diagonal", Diagonal),
                       ("heuristic", Heuristic)):
        assert tuple(actions[dest].choices) == kind.values()
    assert actions["k"].default == SearchOptions().k == 2.0


def test_plan_epsilon_bounds_exact_mode(capsys):
    args = ["plan", MAP, "--start", "0", "0", "--goal", "19", "19", "--json"]
    assert main(args) == 0
    (optimal,) = json.loads(capsys.readouterr().out)["results"]
    assert main(args + ["--method", "astar", "improved", "--epsilon", "1.5"]) == 0
    basic, bounded = json.loads(capsys.readouterr().out)["results"]
    assert bounded["label"] == "improved (exact, k=2, epsilon=1.5)"
    assert optimal["cost"] <= bounded["cost"] <= 1.5 * optimal["cost"] + 1e-9
    assert basic["label"] == "basic A*"  # optimal methods ignore the bound
    assert main(args + ["--epsilon", "0.5"]) == 2
    assert "epsilon must be in [1, 1000], got 0.5" in capsys.readouterr().err


def test_plan_anytime_reports_its_rounds(capsys):
    args = ["plan", MAP, "--start", "0", "0", "--goal", "19", "19", "--json"]
    assert main(args) == 0
    (optimal,) = json.loads(capsys.readouterr().out)["results"]
    assert main(args + ["--anytime", "30"]) == 0
    data = json.loads(capsys.readouterr().out)
    (best,) = data["results"]
    bounds = [r["bound"] for r in data["anytime"]]
    assert bounds == sorted(bounds, reverse=True) and bounds[0] == 3.0 and bounds[-1] == 1.0
    assert all(r["cost"] <= r["bound"] * optimal["cost"] + 1e-9 for r in data["anytime"])
    assert best["cost"] == pytest.approx(optimal["cost"])
    assert best["label"] == "improved (exact, k=2, anytime 30 s: bound 1)"
    assert main(args + ["--anytime", "-1"]) == 2
    assert "--anytime must be seconds >= 0, got -1" in capsys.readouterr().err


# -- hostile and unusual input: one clear line, exit 2 --------------------------------------------
def test_json_has_null_for_an_infinite_clearance(tmp_path, capsys):
    np.save(tmp_path / "empty.npy", np.zeros((3, 4), bool))  # no obstacle: clearance inf
    assert main(["plan", str(tmp_path / "empty.npy"), "--start", "0", "0", "--goal", "3", "2",
                 "--json"]) == 0

    def no_constants(name):
        raise AssertionError(f"{name} is not JSON")

    data = json.loads(capsys.readouterr().out, parse_constant=no_constants)
    (res,) = data["results"]
    assert res["found"] and res["min_clearance"] is None and res["length"] > 0


def test_plot_prints_the_file_it_writes(tmp_path, capsys):
    args = ["plan", MAP, "--start", "0", "0", "--goal", "19", "19", "--plot"]
    assert main(args + [str(tmp_path / "out")]) == 0
    assert capsys.readouterr().out.splitlines()[-1] == f"figure: {tmp_path / 'out.png'}"
    assert (tmp_path / "out.png").read_bytes()[:4] == b"\x89PNG"
    assert main(args + [str(tmp_path / "out.xyz")]) == 2  # refused before any work
    assert "cannot draw a figure as '.xyz'" in capsys.readouterr().err
    assert not (tmp_path / "out.xyz").exists()


def test_rotated_map_server_origin(tmp_path, capsys):
    # nav2's test map has origin [2.0, 3.0, 1.0]: plan, smooth and draw in its rotated frame
    from PIL import Image

    Image.fromarray(np.full((6, 8), 255, np.uint8)).save(tmp_path / "t.png")
    (tmp_path / "t.yaml").write_text("image: t.png\nresolution: 0.1\norigin: [2.0, 3.0, 1.0]\n"
                                     "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n")
    args = ["plan", str(tmp_path / "t.yaml"), "--start", "0", "0", "--goal", "7", "3"]
    assert main(args + ["--smooth", "rk4", "--json", "--plot", str(tmp_path / "t.png")]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["results"][0]["cells"][-1] == [7, 3]
    assert data["smoothed"][0]["points"][-1] == pytest.approx([7.5, 3.5])  # map coordinates
    assert (tmp_path / "t.png").stat().st_size > 1000


_LAUGHS = "".join(f"{c}: &{c} [{', '.join([f'*{p}'] * 9)}]\n" for p, c in zip("abcdefgh",
                                                                              "bcdefghi"))
_LAUGHS = 'a: &a ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]\n' + _LAUGHS
_GOOD = {"image": "ok.pgm", "resolution": "0.05", "origin": "[0.0, 0.0, 0.0]"}


def _hostile_inputs(d: Path) -> list[tuple[str, list[str], str | None, str]]:
    """(id, CLI arguments, the file the message must name, words of the problem) for files
    built in ``d``: each must fail with one line and exit status 2."""
    (d / "ok.pgm").write_bytes(b"P5 2 2 255 " + b"\xff" * 4)
    (d / "dir.map").mkdir()
    (d / "image-dir").mkdir()
    os.mkfifo(d / "pipe.yaml")
    os.mkfifo(d / "pipe.pgm")
    cases = []

    def plan(name: str) -> list[str]:
        return ["plan", str(d / name), "--start", "0", "0", "--goal", "1", "0"]

    def add(name: str, content: bytes | str | None, words: str, named: str | None = None,
            extra: tuple[str, ...] = ()) -> None:
        if content is not None:
            (d / name).write_bytes(content.encode() if isinstance(content, str) else content)
        cases.append((name, plan(name) + list(extra), named or name, words))

    def yaml(name: str, words: str, named: str | None = None, prefix: str = "", **fields):
        meta = {**_GOOD, **fields}
        add(name, prefix + "".join(f"{k}: {v}\n" for k, v in meta.items() if v is not None),
            words, named)

    # MovingAI text maps
    add("empty.map", b"", "missing the 'map' line")
    add("wide.map", "type octile\nheight 1\nwidth 1000000000000\nmap\n...\n", "limit of")
    add("binary.map", bytes(range(256)) * 4, "not an ASCII MovingAI map")
    add("newlines.map", b"\n" * 1_000_000, "missing the 'map' line")
    add("longline.map", b"x" * 1_000_000, "unexpected header line 'xxxx")
    # .npy arrays
    add("empty.npy", b"", "not a readable .npy array")
    add("square.npy", npy_bytes((10**8, 10**8)), "limit of")
    add("strip.npy", npy_bytes((1, 10**12)), "limit of")
    add("truncated.npy", npy_bytes((100, 100), data=bytes(10)), "but the file holds 10")
    add("strings.npy", npy_bytes((2, 2), "<U3", bytes(48)), "boolean, integer or float array")
    add("objects.npy", npy_bytes((1, 1), "|O", bytes(8)), "boolean, integer or float array")
    add("cube.npy", npy_bytes((2, 2, 2), data=bytes(8)), "expected a non-empty 2-D array")
    add("magic.npy", b"\x93NUMPY\x09\x00garbage", ".npy format version 9.0 is not supported")
    add("header.npy", b"\x93NUMPY\x01\x00\x10\x00{'descr': 1}    \n", "not a readable .npy")
    # images
    add("bomb.pgm", b"P5\n100000000 100000000\n255\n" + bytes(16), "limit of")
    add("thin.pgm", b"P5\n8000 8000\n255\n" + bytes(10), "at least 64,000,000 bytes")
    add("bomb.png", png_bytes(100000, 100000), "limit of")
    add("junk.png", b"\x89PNG\r\n\x1a\n" + b"junk" * 10, "cannot read image")
    # map_server YAML: the billion laughs in each field, then odd files and types
    for key in ("image", "mode", "resolution", "origin"):
        yaml(f"laughs-{key}.yaml", "aliases (*name) are not accepted", prefix=_LAUGHS,
             **{key: "*i"})
    add("binary.yaml", b"image: ok.pgm\n\xff\xfe\x00\x81\x80", "not a UTF-8 text file")
    add("deep.yaml", b"image: " + b"[" * 20000 + b"]" * 20000, "nested too deeply")
    add("large.yaml", "#" * 70000, "more than the 65,536")
    add("nul.yaml", "image: ok.pgm\nresolution: 1\0\n", "special characters are not allowed")
    yaml("longname.yaml", "cannot be opened", image="x" * 300 + ".pgm")
    yaml("missing.yaml", "image '", image="missing.pgm")
    yaml("imagedir.yaml", "is a directory", image="image-dir")
    yaml("imagepipe.yaml", "is a named pipe", image="pipe.pgm")
    yaml("imageself.yaml", "cannot read image", image="imageself.yaml")
    yaml("reslist.yaml", "'resolution' must be a number", resolution="[1, 2]")
    yaml("resbig.yaml", "'resolution' must be a number", resolution="1" + "0" * 400)
    yaml("resdigits.yaml", "invalid YAML", resolution="1" + "0" * 5000)
    yaml("resoverflow.yaml", "the limit is 1e+12 m", resolution="1.0e+308")
    yaml("originstr.yaml", "'origin' must be [x, y, yaw] of numbers", origin="[a, b, c]")
    yaml("modelist.yaml", "'mode' must be trinary, scale or raw", mode="[scale]")
    yaml("tag.yaml", "invalid YAML", image="!!python/object/apply:os.system [ls]")
    yaml("noimage.yaml", "missing required key 'image'", image=None)
    # paths
    add("x" * 300 + ".map", None, "cannot be opened")
    add("dir.map", None, "is a directory")
    add("pipe.yaml", None, "is a named pipe")
    add("map.txt", "x", "unsupported map format")
    # parameters
    cases.append(("k", plan("ok.pgm") + ["--k", "1e308"], None,
                  "k must be a finite number in [0, 1e+06], got 1e+308"))
    add("ok.pgm", None, "cannot draw a figure as '.xyz'", str(d / "fig.xyz"),
        extra=("--plot", str(d / "fig.xyz")))
    return cases


_LIMITED_CLI = """import resource, runpy, sys
resource.setrlimit(resource.RLIMIT_AS, (1 << 30, 1 << 30))  # 1 GiB
resource.setrlimit(resource.RLIMIT_CPU, (10, 11))  # 10 s: SIGXCPU kills it
sys.argv[0] = "improved-astar"
runpy.run_module("improved_astar.cli", run_name="__main__", alter_sys=True)
"""


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="named pipes are POSIX")
def test_hostile_inputs_fail_in_one_line(tmp_path):
    from concurrent.futures import ThreadPoolExecutor

    cases = _hostile_inputs(tmp_path)
    assert len(cases) >= 40

    def run(case):
        # the timeout only catches a hang (a pipe opened); CPU and memory are the limits above
        return subprocess.run([sys.executable, "-c", _LIMITED_CLI, *case[1]],
                              capture_output=True, text=True, timeout=60, cwd=tmp_path)

    with ThreadPoolExecutor(max_workers=4) as pool:
        results = list(pool.map(run, cases))
    failures = []
    for (name, _, named, words), r in zip(cases, results, strict=True):
        lines = r.stderr.strip().splitlines()
        ok = (r.returncode == 2 and r.stdout == "" and "Traceback" not in r.stderr
              and len(lines) == 1 and lines[0].startswith("improved-astar: error: ")
              and (named is None or named in lines[0]) and words in lines[0])
        if not ok:
            failures.append(f"{name[:40]}: exit {r.returncode}, stderr {r.stderr[-300:]!r}")
    assert not failures, "\n".join(failures)
