"""Summary statistics against direct computation."""

import math

import numpy as np
import pytest
from scipy import stats

from improved_astar.bench.report import mean_ci, median_ci


def coverage(n: int, rank: int) -> float:
    """P(x_(rank) <= median <= x_(n+1-rank)) for a continuous distribution."""
    return 1 - 2 * stats.binom.cdf(rank - 1, n, 0.5)


@pytest.mark.parametrize("n", [1, 5, 6, 7, 10, 25, 100, 501])
def test_median_ci_is_the_tightest_order_statistic_interval_with_95_percent(n):
    x = np.random.default_rng(n).normal(size=n)
    med, lo, hi = median_ci(list(x))
    assert med == pytest.approx(np.median(x))
    s = np.sort(x)
    ranks = [r for r in range(1, n // 2 + 1) if coverage(n, r) >= 0.95]
    if not ranks:
        assert lo is None and hi is None  # n < 6
        assert n < 6
        return
    r = max(ranks)
    assert (lo, hi) == (s[r - 1], s[n - r])


def test_median_ci_covers_the_true_median_about_95_percent_of_the_time():
    rng = np.random.default_rng(0)
    hits = 0
    for _ in range(400):
        _, lo, hi = median_ci(list(rng.exponential(size=40)))
        hits += lo <= math.log(2) <= hi
    assert 0.92 <= hits / 400 <= 0.995


def test_mean_ci_matches_scipy():
    x = np.random.default_rng(3).normal(5, 2, size=30)
    m, lo, hi = mean_ci(list(x))
    ref = stats.t.interval(0.95, len(x) - 1, loc=x.mean(), scale=stats.sem(x))
    assert m == pytest.approx(x.mean()) and (lo, hi) == pytest.approx(ref)
    assert math.isnan(mean_ci([1.0])[1]) and math.isnan(mean_ci([])[0])
    assert mean_ci([1.0, None, float("nan"), 3.0])[0] == 2.0  # missing values are skipped


def test_box_figure_one_panel_per_metric_planners_along_x_pipelines_as_colours():
    from improved_astar.bench.report import BOX_METRICS, box_figure

    rng = np.random.default_rng(3)
    groups = {}
    for planner, t in (("astar", 1e-4), ("rrtstar", 0.2)):
        times = list(t * (1 + rng.random(8)))
        for pipe in ("none", "rk4"):
            groups[(planner, pipe)] = [
                {"job_id": f"{planner}{i}", "plan_time": times[i],
                 "pipeline_time": 0.0 if pipe == "none" else 0.002,
                 "length": 30 + rng.random(), "inflection_points": 10, "total_turning": 3.0,
                 "max_curvature": 1.0, "min_clearance": 0.2} for i in range(8)]
    fig = box_figure("random:20x20:0.2", groups)
    axes = fig.axes
    assert len(axes) == 2 + len(BOX_METRICS)  # plan time, smoothing time, the metrics
    plan_ax, smooth_ax, length_ax = axes[0], axes[1], axes[2]
    assert plan_ax.get_yscale() == smooth_ax.get_yscale() == "log"
    assert length_ax.get_yscale() == "linear"
    assert [t.get_text() for t in plan_ax.get_xticklabels()] == ["astar", "rrtstar"]
    # planning time: one box per planner over its 8 runs (not one per pipeline, not 16 runs)
    plan_boxes = [p for p in plan_ax.patches]
    assert len(plan_boxes) == 2
    medians = sorted(line.get_ydata()[0] for line in plan_ax.lines
                     if line.get_gid() == "median")
    expected = sorted(np.median([r["plan_time"] * 1e3 for r in groups[(p, "none")]])
                      for p in ("astar", "rrtstar"))
    assert medians == pytest.approx(expected)
    # smoothing: only the pipeline that smooths; the metrics: a box per planner x pipeline,
    # coloured by pipeline
    assert len(smooth_ax.patches) == 2
    colours = {tuple(p.get_facecolor()) for p in length_ax.patches}
    assert len(length_ax.patches) == 4 and len(colours) == 2
