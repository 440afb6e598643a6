"""Jobs: plain data, stable ids that change exactly when the result could."""

import pickle

import pytest

from improved_astar.bench.configs import PipelineConfig, PlannerConfig
from improved_astar.bench.jobs import Job, make_jobs

ASTAR = PlannerConfig("astar", "grid", {"method": "astar"}, description="basic")
NONE = PipelineConfig("none")


def test_order_seeds_and_round_trip():
    rrt = PlannerConfig("rrt", "ompl", {"range": 2.0}, "RRT")
    jobs = make_jobs(["random:8x8:0.1:1", "random:8x8:0.1:2"], [ASTAR, rrt], [NONE], runs=2,
                     seed=7)
    assert [(j.problem[-1], j.planner_name, j.seed) for j in jobs] == [
        ("1", "astar", 7), ("1", "astar", 8), ("1", "rrt", 7), ("1", "rrt", 8),
        ("2", "astar", 7), ("2", "astar", 8), ("2", "rrt", 7), ("2", "rrt", 8)]
    assert len({j.job_id for j in jobs}) == 8
    for j in jobs:
        again = Job.from_dict(pickle.loads(pickle.dumps(j.to_dict())))
        assert again == j and again.job_id == j.job_id


def test_id_changes_with_what_matters_only():
    [base] = make_jobs(["random:8x8:0.1:1"], [ASTAR], [NONE])
    reworded = PlannerConfig("astar", "grid", {"method": "astar"}, description="other words")
    assert make_jobs(["random:8x8:0.1:1"], [reworded], [NONE])[0].job_id == base.job_id
    assert make_jobs(["random:8x8:0.1:1"], [ASTAR], [NONE],
                     data_dir="/elsewhere")[0].job_id == base.job_id
    changed = [
        make_jobs(["random:8x8:0.1:2"], [ASTAR], [NONE]),
        make_jobs(["random:8x8:0.1:1"], [PlannerConfig("astar", "grid", {"method": "theta*"})],
                  [NONE]),
        make_jobs(["random:8x8:0.1:1"], [ASTAR], [NONE, PipelineConfig("rk4", ("rk4",))]),
        make_jobs(["random:8x8:0.1:1"], [ASTAR], [NONE], seed=2),
        make_jobs(["random:8x8:0.1:1"], [ASTAR], [NONE], time_limit=2.0),
        make_jobs(["random:8x8:0.1:1"], [ASTAR], [NONE], robot="circle:0.2"),
    ]
    ids = {c[0].job_id for c in changed}
    assert len(ids) == len(changed) and base.job_id not in ids


def test_bad_arguments():
    with pytest.raises(ValueError, match="seed must be >= 1"):
        make_jobs(["random:8x8:0.1:1"], [ASTAR], [NONE], seed=0)
    with pytest.raises(ValueError, match="runs must be >= 1"):
        make_jobs(["random:8x8:0.1:1"], [ASTAR], [NONE], runs=0)
    with pytest.raises(ValueError, match="time limit"):
        make_jobs(["random:8x8:0.1:1"], [ASTAR], [NONE], time_limit=0)
    with pytest.raises(ValueError, match="no planner"):
        make_jobs(["random:8x8:0.1:1"], [], [NONE])
