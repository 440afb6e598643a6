"""planners/*.toml: every shipped file loads; bad files get errors naming the file and key."""

import re
from pathlib import Path

import pytest

from improved_astar.bench.configs import (
    ConfigError,
    load_pipeline,
    load_pipelines,
    load_planner,
    load_planners,
    ompl_setter,
)

REPO = Path(__file__).resolve().parents[2]
PLANNERS = REPO / "planners"


def write(tmp_path: Path, name: str, text: str) -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


def test_every_shipped_planner_and_pipeline_loads():
    planners = {c.name: c for c in load_planners(PLANNERS)}
    for k in ("0", "0.1", "1", "2", "5", "10"):
        for mode in ("paper", "exact"):
            c = planners[f"improved_k{k}_{mode}"]
            assert c.type == "grid"
            assert c.params["k"] == float(k) and c.params["mode"] == mode
    assert planners["astar"].params["method"] == "astar"
    assert planners["thetastar"].params["method"] == "theta*"
    for k in ("0", "0.1", "0.25", "0.5", "1", "2", "5", "10"):
        c = planners[f"improved_thetastar_k{k}"]
        assert c.type == "grid" and c.params == {"method": "improved-theta*", "k": float(k)}
    for k in ("0", "0.1", "0.25", "0.5", "1", "2"):
        c = planners[f"improved_visibility_k{k}"]
        assert c.params == {"method": "improved-visibility", "k": float(k)}
    assert {planners[n].planner for n in ("rrtstar", "prm", "rrtconnect")} == {
        "RRTstar", "PRM", "RRTConnect"}
    assert not planners["rrtstar"].deterministic and planners["astar"].deterministic
    pipes = {p.name: p for p in load_pipelines(PLANNERS)}
    assert pipes["none"].stages == ()
    assert pipes["reduceVertices+rk4"].stages == ("reduceVertices", "rk4")
    assert pipes["reduceVertices+rk4"].key == "reduceVertices_rk4"
    assert {"rk4", "reduceVertices", "partialShortcutPath", "smoothBSpline"} <= set(pipes)


def test_round_trip_through_plain_data():
    from improved_astar.bench.configs import PipelineConfig, PlannerConfig

    c = load_planner(PLANNERS / "rrtstar.toml")
    assert PlannerConfig.from_dict(c.to_dict()).to_dict() == c.to_dict()
    p = load_pipeline(PLANNERS / "pipelines" / "reduceVertices+rk4.toml")
    assert PipelineConfig.from_dict(p.to_dict()) == PipelineConfig(p.name, p.stages,
                                                                   p.description)


@pytest.mark.parametrize("text, key, words", [
    ('typ = "grid"\n', "typ", "did you mean 'type'"),
    ('type = "gird"\n', "type", "unknown planner type 'gird'"),
    ('type = "grid"\n[params]\nmethod = "improved"\nkk = 2.0\n', "params.kk", "did you mean 'k'"),
    ('type = "grid"\n[params]\nk = -1.0\n', "params.k", "bad value -1.0"),
    ('type = "grid"\n[params]\nmode = "papr"\n', "params.mode", "bad value 'papr'"),
    ('type = "ompl"\nplanner = "RRTstr"\n', "planner", "did you mean 'RRTstar'"),
    ('type = "ompl"\nplanner = "RRTstar"\n[params]\nrnage = 2.0\n', "params.rnage",
     "did you mean 'range'"),
    ('type = "ompl"\nplanner = "PRM"\n[params]\nmax_nearest_neighbors = "ten"\n',
     "params.max_nearest_neighbors", "bad value 'ten'"),
    ('type = "ompl"\n', "planner", "missing"),
    ('type = "grid"\nplanner = "RRTstar"\n', "planner", "only used with type"),
    ('description = "no type"\n', "type", "missing"),
    ('type = "grid"\nparams = 3\n', "params", "must be a table"),
])
def test_bad_planner_file_names_file_and_key(tmp_path, text, key, words):
    path = write(tmp_path, "bad.toml", text)
    with pytest.raises(ConfigError) as err:
        load_planner(path)
    msg = str(err.value)
    assert msg.startswith(f"{path}: {key}: "), msg
    assert words in msg
    assert err.value.key == key and err.value.path == str(path)


def test_invalid_toml_names_the_file(tmp_path):
    path = write(tmp_path, "broken.toml", 'type = "grid\n')
    with pytest.raises(ConfigError, match=r"broken\.toml: invalid TOML"):
        load_planner(path)


@pytest.mark.parametrize("text, key, words", [
    ('stages = ["reduceVertice"]\n', "stages[0]", "did you mean 'reduceVertices'"),
    ('stages = ["rk4", "smoothBspline"]\n', "stages[1]", "did you mean 'smoothBSpline'"),
    ('stage = ["rk4"]\n', "stage", "did you mean 'stages'"),
    ('stages = "rk4"\n', "stages", "must be a list"),
    ('description = "x"\n', "stages", "missing"),
])
def test_bad_pipeline_file_names_file_and_key(tmp_path, text, key, words):
    path = write(tmp_path, "p.toml", text)
    with pytest.raises(ConfigError) as err:
        load_pipeline(path)
    assert str(err.value).startswith(f"{path}: {key}: ")
    assert words in str(err.value)


def test_unknown_configuration_name_suggests_the_closest(tmp_path):
    with pytest.raises(ConfigError, match=r"no planner configuration named 'rrtstr'.*'rrtstar'"):
        load_planners(PLANNERS, ["rrtstr"])
    with pytest.raises(ConfigError, match=r"no pipeline named 'rk5'.*'rk4'"):
        load_pipelines(PLANNERS, ["rk5"])


def test_adding_a_planner_is_adding_a_file(tmp_path):
    write(tmp_path, "my_rrt.toml", 'type = "ompl"\nplanner = "RRT"\n[params]\nrange = 3.0\n')
    (tmp_path / "pipelines").mkdir()
    write(tmp_path / "pipelines", "bs.toml", 'stages = ["smoothBSpline"]\n')
    [c] = load_planners(tmp_path)
    assert (c.name, c.planner, c.params) == ("my_rrt", "RRT", {"range": 3.0})
    [p] = load_pipelines(tmp_path)
    assert (p.name, p.stages) == ("bs", ("smoothBSpline",))


def test_ompl_setter_names():
    assert ompl_setter("range") == "setRange"
    assert ompl_setter("goal_bias") == "setGoalBias"
    assert ompl_setter("max_nearest_neighbors") == "setMaxNearestNeighbors"


def test_a_sweep_is_one_file_with_a_matrix(tmp_path):
    write(tmp_path, "sweep.toml", 'description = "k = {k}, {mode}"\ntype = "grid"\n'
                                  'name = "imp_k{k}_{mode}"\n[params]\nmethod = "improved"\n'
                                  '[matrix]\nk = [0.0, 0.5, 2.0]\nmode = ["exact", "paper"]\n')
    configs = load_planners(tmp_path)
    assert [c.name for c in configs] == ["imp_k0_exact", "imp_k0_paper", "imp_k0.5_exact",
                                         "imp_k0.5_paper", "imp_k2_exact", "imp_k2_paper"]
    c = configs[3]
    assert c.params == {"method": "improved", "k": 0.5, "mode": "paper"}
    assert c.description == "k = 0.5, paper" and c.source.endswith("sweep.toml")
    assert [c.name for c in load_planners(tmp_path, ["imp_k2_paper"])] == ["imp_k2_paper"]
    with pytest.raises(ConfigError, match="a sweep of 6"):
        load_planner(tmp_path / "sweep.toml")


@pytest.mark.parametrize("text, key, words", [
    ('type = "grid"\nname = "x"\n', "name", "only used with a [matrix]"),
    ('type = "grid"\n[matrix]\nk = [1.0]\n', "name", "missing: a template"),
    ('type = "grid"\nname = "x_{k}"\n[matrix]\nk = []\n', "matrix", "non-empty lists"),
    ('type = "grid"\nname = "x_{k}"\n[matrix]\nk = [1.0]\nmode = ["paper"]\n', "name",
     "missing mode"),
    ('type = "grid"\nname = "x"\n[matrix]\nk = [1.0, 2.0]\n', "name", "every matrix key"),
    ('type = "grid"\nname = "x_{k}"\n[matrix]\nk = [-1.0]\n', "params.k", "bad value -1.0"),
    ('type = "grid"\nname = "x {k}"\n[matrix]\nk = [1.0]\n', "name", "not a valid"),
])
def test_bad_sweeps_name_the_file_and_key(tmp_path, text, key, words):
    p = write(tmp_path, "sweep.toml", text)
    with pytest.raises(ConfigError, match=re.escape(f"{p}: {key}") + ".*" + re.escape(words)):
        load_planners(tmp_path)


def test_one_name_is_one_configuration(tmp_path):
    write(tmp_path, "a.toml", 'type = "grid"\nname = "b_{k}"\n[matrix]\nk = [1.0]\n')
    write(tmp_path, "b_1.toml", 'type = "grid"\n')
    with pytest.raises(ConfigError, match="'b_1' is also defined in"):
        load_planners(tmp_path)
