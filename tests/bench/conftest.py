from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
PLANNERS = REPO / "planners"


@pytest.fixture(scope="session")
def reproduction(tmp_path_factory):
    """``reproduce`` on a handful of maps (2 per density, 1 run each), run once for the tests
    of all the reproduction's modules: (its output directory, the report's text)."""
    from improved_astar.bench.engines import InProcessEngine
    from improved_astar.bench.reproduce import reproduce

    out = tmp_path_factory.mktemp("reproduce")
    text = reproduce(out, InProcessEngine(), maps=2, comparator_maps=1, runs=1,
                     time_limit=0.05, progress=False, config_dir=PLANNERS)
    return out, text
