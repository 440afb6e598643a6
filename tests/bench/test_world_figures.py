"""Path figures of user problems without a grid."""

from improved_astar.bench.world_figures import write_world_figures
from tests.bench.conftest import REPO

SPEC = f"{REPO / 'examples' / 'own_problem.py'}:problem"


def test_one_figure_per_gridless_user_problem(tmp_path):
    recs = [{"status": "ok", "problem": SPEC, "planner": p, "pipeline_names": ["none", "rk4"],
             "pipelines": {"none": {"path": [[1, 1], [10, 18], [19, 19]]},
                           "rk4": {"path": [[1, 1], [9, 18.5], [19, 19]]}}}
            for p in ("a", "b")]
    recs.append({"status": "ok", "problem": "random:8x8:0.1:1", "planner": "a",
                 "pipeline_names": ["none"], "pipelines": {}})
    [fig] = write_world_figures(recs, tmp_path)
    assert fig.name.startswith("paths_") and fig.name.endswith("own_problem.py_problem.png")
    assert fig.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and fig.stat().st_size > 10000
    assert write_world_figures(recs, tmp_path, max_figures=0) == []
