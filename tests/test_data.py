"""The files shipped with the package."""

from __future__ import annotations

import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from improved_astar.maps.readers import load_map
from tests.conftest import PAPER_MAPS


def test_paper_maps_ship_with_start_and_goal():
    from improved_astar import load_scenarios

    problems = load_scenarios(PAPER_MAPS / "paper.scen")
    names = [p.map_name for p in problems]
    assert names == ["single_obstacle.yaml", "narrow_channel.yaml", "random20.yaml",
                     "random30.yaml"]
    for p in problems:
        g = load_map(PAPER_MAPS / p.map_name)
        assert g.shape == (20, 20) and p.start == (0, 0) and p.goal == (19, 19)
        assert g.is_free(*p.start) and g.is_free(*p.goal)
    assert load_map(PAPER_MAPS / "random20.yaml").obstacle_ratio == pytest.approx(0.20)
    assert load_map(PAPER_MAPS / "random30.yaml").obstacle_ratio == pytest.approx(0.30)


REPO = PAPER_MAPS.parents[1]
SHIPPED = REPO / "src" / "improved_astar" / "data"
# the repository's user-facing copies, and the package's: what a test keeps identical
COPIES = {REPO / "planners": SHIPPED / "planners", PAPER_MAPS: SHIPPED / "maps"}


def _data_files(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file() and p.suffix in (".toml", ".yaml", ".pgm", ".scen")}


@pytest.mark.parametrize("source", sorted(COPIES), ids=lambda p: p.name)
def test_the_packaged_copies_equal_the_repositorys(source):
    packaged = COPIES[source]
    assert _data_files(packaged) == _data_files(source), (
        f"{packaged} differs from {source}: after editing {source}, copy it over "
        f"(cp -r {source.relative_to(REPO)}/. {packaged.relative_to(REPO)}/)")
    assert len(_data_files(source)) >= 9


@pytest.mark.slow
def test_a_built_wheel_finds_its_data_from_any_directory(tmp_path):
    """What a normal install (``pip install .``) gives: the wheel, unpacked away from the
    repository, run from an empty directory."""
    built = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w",
                            str(tmp_path / "dist"), str(REPO)],
                           capture_output=True, text=True, timeout=600)
    assert built.returncode == 0, built.stderr
    [wheel] = (tmp_path / "dist").glob("improved_astar-*.whl")
    site = tmp_path / "site"
    with zipfile.ZipFile(wheel) as zf:
        names = set(zf.namelist())
        assert {"improved_astar/data/maps/paper.scen", "improved_astar/data/planners/astar.toml",
                "improved_astar/data/planners/pipelines/rk4.toml"} <= names
        zf.extractall(site)
    empty = tmp_path / "elsewhere"
    empty.mkdir()
    env = {"PYTHONPATH": str(site), "PATH": os.environ.get("PATH", "")}
    listed = subprocess.run([sys.executable, "-m", "improved_astar.bench", "--list"], cwd=empty,
                            capture_output=True, text=True, timeout=300, env=env)
    assert listed.returncode == 0, listed.stderr
    assert "improved_k2_exact" in listed.stdout and "reduceVertices+rk4" in listed.stdout
    code = ("from improved_astar.bench.problems import expand_specs, load_problem; "
            "print([load_problem(s).grid.shape for s in expand_specs(['paper'])])")
    loaded = subprocess.run([sys.executable, "-c", code], cwd=empty, capture_output=True,
                            text=True, timeout=300, env=env)
    assert loaded.returncode == 0, loaded.stderr
    assert loaded.stdout.strip() == str([(20, 20)] * 4)


def _make_paper_maps():
    import importlib.util

    spec = importlib.util.spec_from_file_location("make_paper_maps",
                                                  PAPER_MAPS / "make_paper_maps.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_random30_is_the_first_seed_whose_k0_row_is_the_papers():
    """Table 1's map: the seed in its YAML draws exactly the shipped map; there, every k = 0
    search of Table 1 (basic, textbook, paper and exact mode at k = 0) gives the paper's whole
    k = 0 row (30.38, 24 nodes without start and goal, 13 inflection points), and no smaller
    seed does."""
    import re

    import numpy as np

    from improved_astar.bench.reproduce import PAPER_TABLE1

    mpm = _make_paper_maps()
    seed = int(re.search(r"seed (\d+)", (PAPER_MAPS / "random30.yaml").read_text())[1])
    occ = mpm.random_occupancy(0.3, seed)
    np.testing.assert_array_equal(occ, load_map(PAPER_MAPS / "random30.yaml").occupancy)
    assert set(mpm.K0_SEARCHES) == {"astar", "textbook", "improved_k0_paper",
                                    "improved_k0_exact"}
    for search in mpm.K0_SEARCHES.values():
        assert mpm.k0_row(occ, search) == PAPER_TABLE1[0][:3]
    scan = mpm.table1_seed_scan(seed + 1)
    assert scan["seed"] == seed and scan["matches"] == [seed]
    assert scan["basic_hits"] >= 1 and scan["length_hits"] >= scan["basic_hits"]
    assert seed < mpm.SEEDS_TRIED
