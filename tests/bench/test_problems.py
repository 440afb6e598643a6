"""Problem specs: generated random maps, MovingAI scenarios, map files."""

from pathlib import Path

import numpy as np
import pytest

from improved_astar.bench.problems import (
    ProblemError,
    expand_specs,
    load_problem,
    random_map,
    reachable,
)

SHARED = Path(__file__).resolve().parents[3] / "shared"
MOVINGAI = SHARED / "data" / "movingai"


def bfs_reachable(occ: np.ndarray, start, goal) -> bool:
    """Plain breadth-first search over 4-neighbours (the reference for ``reachable``)."""
    h, w = occ.shape
    seen = {start}
    frontier = [start]
    while frontier:
        x, y = frontier.pop()
        if (x, y) == goal:
            return True
        for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            n = (x + dx, y + dy)
            if 0 <= n[0] < w and 0 <= n[1] < h and not occ[n[1], n[0]] and n not in seen:
                seen.add(n)
                frontier.append(n)
    return False


def test_random_map_density_determinism_and_connectivity():
    for seed in range(20):
        g = random_map(20, 20, 0.3, seed)
        assert g.shape == (20, 20)
        assert int(g.occupancy.sum()) == round(0.3 * 398)
        assert not g.occupancy[0, 0] and not g.occupancy[19, 19]
        assert bfs_reachable(g.occupancy, (0, 0), (19, 19))
        assert np.array_equal(g.occupancy, random_map(20, 20, 0.3, seed).occupancy)
    assert not np.array_equal(random_map(20, 20, 0.3, 1).occupancy,
                              random_map(20, 20, 0.3, 2).occupancy)
    # a rectangular map keeps (height, width) = numpy's (rows, columns)
    assert random_map(7, 4, 0.2, 0).shape == (4, 7)


def test_reachable_agrees_with_bfs_and_forbids_corner_cutting():
    rng = np.random.default_rng(5)
    for _ in range(200):
        occ = rng.random((8, 9)) < 0.4
        occ[0, 0] = occ[7, 8] = False
        assert reachable(occ, (0, 0), (8, 7)) == bfs_reachable(occ, (0, 0), (8, 7))
    # two free cells touching only at a corner are not connected
    occ = np.array([[False, True], [True, False]])
    assert not reachable(occ, (0, 0), (1, 1))


def test_random_map_rejects_impossible_density():
    with pytest.raises(ProblemError, match="density"):
        random_map(10, 10, 1.0, 0)
    with pytest.raises(ProblemError, match="no connected"):
        random_map(4, 4, 0.95, 0)


def test_expand_specs_ranges_and_errors():
    specs = expand_specs(["random:20x20:0.30:0-2", "movingai:arena:3-4", "random:20x20:0.3:1"])
    assert specs == ["random:20x20:0.3:0", "random:20x20:0.3:1", "random:20x20:0.3:2",
                     "movingai:arena:3", "movingai:arena:4"]
    with pytest.raises(ProblemError, match="unknown problem kind 'randum'"):
        expand_specs(["randum:20x20:0.3:1"])
    with pytest.raises(ProblemError, match="empty range"):
        expand_specs(["random:20x20:0.3:5-2"])
    with pytest.raises(ProblemError, match="expected random"):
        expand_specs(["random:20:0.3:1"])


def test_random_problem_has_corner_start_and_goal():
    p = load_problem("random:12x10:0.2:4")
    assert (p.start, p.goal) == ((0, 0), (11, 9))
    assert p.family == "random:12x10:0.2"
    assert np.array_equal(p.grid.occupancy, random_map(12, 10, 0.2, 4).occupancy)


@pytest.mark.skipif(not MOVINGAI.is_dir(), reason="shared MovingAI data not present")
def test_movingai_scenario_problem():
    from improved_astar.maps import load_scenarios

    p = load_problem("movingai:arena:7", data_dir=MOVINGAI)
    scen = load_scenarios(MOVINGAI / "arena.map.scen")[7]
    assert (p.start, p.goal) == (scen.start, scen.goal)
    assert p.grid.shape == (49, 49) and p.family == "movingai:arena"
    # the MAPF naming: maze-32-32-2.map pairs with maze-32-32-2-random-1.scen
    q = load_problem("movingai:maze-32-32-2:0", data_dir=MOVINGAI)
    assert q.grid.shape == (32, 32)
    with pytest.raises(ProblemError, match="only"):
        load_problem("movingai:arena:100000", data_dir=MOVINGAI)
    with pytest.raises(ProblemError, match="not found"):
        load_problem("movingai:no-such-map:0", data_dir=MOVINGAI)


def test_map_file_problem_checks_start_and_goal(tmp_path):
    occ = np.zeros((5, 6), bool)
    occ[:, 3] = True
    np.save(tmp_path / "wall.npy", occ)
    path = tmp_path / "wall.npy"
    with pytest.raises(ProblemError, match="not reachable"):
        load_problem(f"map:{path}:0,0:5,4")
    with pytest.raises(ProblemError, match=r"goal cell \(3, 1\) is outside the map or blocked"):
        load_problem(f"map:{path}:0,0:3,1")
    occ[2, 3] = False
    np.save(tmp_path / "gap.npy", occ)
    p = load_problem(f"map:{tmp_path / 'gap.npy'}:0,0:5,4")
    assert (p.start, p.goal) == ((0, 0), (5, 4))


def test_paper_maps_come_from_the_shipped_scenario_file():
    from improved_astar.maps import load_scenarios
    from tests.conftest import REPO

    specs = expand_specs(["paper"])
    scen = load_scenarios(REPO / "examples" / "maps" / "paper.scen")
    assert specs == [f"paper:{Path(s.map_name).stem}" for s in scen]
    for spec, s in zip(specs, scen, strict=True):
        p = load_problem(spec)
        assert (p.start, p.goal) == (s.start, s.goal) and p.grid.shape == (20, 20)
    with pytest.raises(ProblemError, match="no paper map 'nope'"):
        load_problem("paper:nope")


def test_every_load_hands_out_a_new_grid_object():
    # caches kept with a GridMap (distance fields, landmarks) must not outlive one run
    a, b = load_problem("paper:random20"), load_problem("paper:random20")
    assert a.grid is not b.grid
    assert np.array_equal(a.grid.occupancy, b.grid.occupancy)


@pytest.mark.skipif(not MOVINGAI.is_dir(), reason="shared MovingAI data not present")
def test_movingai_buckets_all_and_map_globs():
    from improved_astar.maps import load_scenarios

    scen = load_scenarios(MOVINGAI / "arena.map.scen")
    in_buckets = [i for i, s in enumerate(scen) if s.bucket in (2, 3)]
    assert in_buckets  # the file's first column
    assert expand_specs(["movingai:arena:b2-3"], data_dir=MOVINGAI) == [
        f"movingai:arena:{i}" for i in in_buckets]
    assert len(expand_specs(["movingai:arena:all"], data_dir=MOVINGAI)) == len(scen)
    # a glob covers every map with a scenario file, in name order
    maps = sorted(p.stem for p in MOVINGAI.glob("*.map"))
    by_map = {}
    for spec in expand_specs(["movingai:*:b0"], data_dir=MOVINGAI):
        by_map.setdefault(spec.split(":")[1], []).append(spec)
    assert sorted(by_map) == [m for m in maps if any(
        s.bucket == 0 for s in load_scenarios(next(MOVINGAI.glob(f"{m}*.scen"))))]
    assert list(by_map) == sorted(by_map)
    # each problem keeps the published length
    i = in_buckets[0]
    p = load_problem(f"movingai:arena:{i}", data_dir=MOVINGAI)
    assert p.reference_length == scen[i].optimal_length
    with pytest.raises(ProblemError, match="no scenario matches"):
        expand_specs(["movingai:arena:b900"], data_dir=MOVINGAI)
    with pytest.raises(ProblemError, match="no map with scenarios matches 'nothing\\*'"):
        expand_specs(["movingai:nothing*:all"], data_dir=MOVINGAI)
    with pytest.raises(ProblemError, match="unknown scenario selection"):
        expand_specs(["movingai:arena:x3"], data_dir=MOVINGAI)


USER_MODULE = '''
import numpy as np
from ompl import base as ob, geometric as og

from improved_astar.maps import GridMap


def _space():
    space = ob.RealVectorStateSpace(2)
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(0.0)
    bounds.setHigh(10.0)
    space.setBounds(bounds)
    return space


def _state(space, x, y):
    s = space.allocState()
    s[0], s[1] = x, y
    return s


def setup_only():
    space = _space()
    ss = og.SimpleSetup(space)
    ss.setStateValidityChecker(lambda s: (s[0] - 5) ** 2 + (s[1] - 5) ** 2 > 4)
    ss.setStartAndGoalStates(_state(space, 1, 1), _state(space, 9, 9))
    return ss


def with_grid():
    ss = setup_only()
    return ss, GridMap(np.zeros((20, 20), bool), resolution=0.5)


def no_world():
    return setup_only(), None


def si_and_pdef():
    space = _space()
    si = ob.SpaceInformation(space)
    si.setStateValidityChecker(lambda s: True)
    si.setup()
    pdef = ob.ProblemDefinition(si)
    pdef.setStartAndGoalStates(_state(space, 1, 2), _state(space, 8, 3))
    return si, pdef, lambda points: np.full(len(points), 3.0)


def wrong():
    return 42


def fails():
    raise RuntimeError("no licence")


def three_d():
    space = ob.RealVectorStateSpace(3)
    bounds = ob.RealVectorBounds(3)
    bounds.setLow(0.0)
    bounds.setHigh(1.0)
    space.setBounds(bounds)
    return og.SimpleSetup(space)
'''


def test_user_problem_forms_and_errors(tmp_path, monkeypatch):
    (tmp_path / "my_problems.py").write_text(USER_MODULE)
    f = tmp_path / "my_problems.py"
    p = load_problem(f"{f}:setup_only")
    assert p.is_user and p.grid is None and p.clearance is None
    assert p.family == f"{f}:setup_only" and p.reference_length is None
    n = load_problem(f"{f}:no_world")
    assert n.is_user and n.grid is None and n.clearance is None
    # a GridMap: the start and goal become its cells (0.5 m cells: (1, 1) m is cell (2, 2))
    g = load_problem(f"{f}:with_grid")
    assert g.grid.shape == (20, 20) and (g.start, g.goal) == ((2, 2), (18, 18))
    # si + pdef become a SimpleSetup with the same start and goal, the clearance is kept
    q = load_problem(f"{f}:si_and_pdef")
    pdef = q.setup.getProblemDefinition()
    from improved_astar.bench.problems import _start_states

    assert [[s[0], s[1]] for s in _start_states(pdef)] == [[1.0, 2.0]]
    assert list(q.clearance(np.zeros((2, 2)))) == [3.0, 3.0]
    # module:function from the current directory, as a user types it
    monkeypatch.chdir(tmp_path)
    monkeypatch.syspath_prepend(str(tmp_path))
    assert load_problem("my_problems:setup_only").is_user
    assert expand_specs(["my_problems:setup_only", "pkg.sub:fn"]) == [
        "my_problems:setup_only", "pkg.sub:fn"]  # the form only: nothing imported yet
    for spec, message in (
            ("no_such_module:problem", "cannot import 'no_such_module'"),
            ("my_problems:nope", "has no function 'nope' \\(functions: fails, no_world, setup"),
            (f"{f}:wrong", "returned \\(int\\); expected one of og.SimpleSetup"),
            (f"{f}:fails", "calling fails\\(\\) failed: RuntimeError: no licence"),
            (f"{f}:three_d", "RealVectorStateSpace"),
            (f"{tmp_path / 'absent.py'}:problem", "no such file")):
        with pytest.raises(ProblemError, match=message):
            load_problem(spec)


@pytest.mark.skipif(not MOVINGAI.is_dir(), reason="shared MovingAI data not present")
def test_movingai_map_given_as_a_path_needs_no_data_dir(monkeypatch):
    monkeypatch.delenv("IMPROVED_ASTAR_MOVINGAI", raising=False)
    path = MOVINGAI / "maze-32-32-2.map"
    specs = expand_specs([f"movingai:{path}:b3"])
    assert specs and all(s.startswith(f"movingai:{path}:") for s in specs)
    p = load_problem(specs[0])
    assert p.grid.shape == (32, 32) and p.reference_length > 0
    with pytest.raises(ProblemError, match="--data-dir"):
        expand_specs(["movingai:arena:all"])
