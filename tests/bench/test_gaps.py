"""The optimality gap section of the summary."""

from improved_astar.bench.gaps import gap_section


def record(planner, length, ref=10.0, family="movingai:arena", status="ok"):
    return {"status": status, "family": family, "planner": planner, "reference_length": ref,
            "pipelines": {"none": {"length": length,
                                   "optimality_gap": None if ref is None else length / ref - 1}}}


def test_gap_rows_count_optimal_and_shorter_paths():
    recs = [record("astar", 10.0), record("astar", 10.004), record("theta", 9.5),
            record("theta", 10.5), record("theta", 11.0), record("bad", 5.0, status="error"),
            record("norefs", 3.0, ref=None)]
    lines = gap_section(recs)
    rows = {line.split(" | ")[1]: line for line in lines if line.startswith("| movingai")}
    assert set(rows) == {"astar", "theta"}  # failed jobs and problems without a length: out
    # scenarios, at the optimum (within 0.005 cells), below, median, mean, max
    assert "| none | 2 | 2 | 0 | +0.02 % (n<6) | +0.02 % | +0.04 % |" in rows["astar"]
    assert "| none | 3 | 0 | 1 | +5.00 % (n<6) | +3.33 % | +10.00 % |" in rows["theta"]


def test_no_published_lengths_no_section():
    assert gap_section([record("astar", 10.0, ref=None)]) == []
