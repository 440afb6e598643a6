"""MovingAI scenario files."""

from __future__ import annotations

import pytest

from improved_astar.errors import MapFormatError
from improved_astar.maps.scenarios import load_scenarios


def test_reads_every_shared_scenario_file(movingai):
    files = sorted(movingai.glob("*.scen"))
    assert len(files) == 7
    counts = {f.name: len(load_scenarios(f)) for f in files}
    assert counts["arena.map.scen"] == 160
    assert all(n > 100 for n in counts.values())
    first = load_scenarios(movingai / "arena.map.scen")[0]
    assert first.start == (1, 11) and first.goal == (1, 12) and first.optimal_length == 1.0


def test_version_1_and_1_0(tmp_path):
    old = tmp_path / "old.scen"  # the older space-separated layout, 2-decimal lengths
    old.write_text("version 1.0\n0 maps/dao/arena.map 49 49 1 13 4 12 3.41\r\n"
                   "1 maps/dao/arena.map 49 49 2 2 5 5 4.24\r\n")
    a, b = load_scenarios(old)
    assert a.start == (1, 13) and a.goal == (4, 12) and a.optimal_length == 3.41
    assert b.bucket == 1 and b.map_name == "maps/dao/arena.map"
    new = tmp_path / "a.scen"
    new.write_text("version 1\n3\tm.map\t10\t12\t1\t2\t8\t9\t10.5\n")
    (s,) = load_scenarios(new)
    assert (s.bucket, s.map_name, s.width, s.height) == (3, "m.map", 10, 12)
    assert s.start == (1, 2) and s.goal == (8, 9) and s.optimal_length == 10.5


@pytest.mark.parametrize("text, line, words", [
    ("", 1, "version"),
    ("version 2\n", 1, "unsupported"),
    ("version 1\n0\tm\t10\t10\t1\t1\t2\n", 2, "9 fields"),
    ("version 1\n0\tm\t10\t10\t1\t1\t2\tx\t3.0\n", 2, "non-numeric"),
    ("version 1\n\n0\tm\t10\t10\t1\t1\t20\t2\t3.0\n", 3, "outside"),
    ("version 1\n0\tm\t10\t10\t1\t1\t2\t2\tnan\n", 2, "finite"),
])
def test_malformed_scenarios_name_the_line(tmp_path, text, line, words):
    p = tmp_path / "bad.scen"
    p.write_text(text)
    with pytest.raises(MapFormatError, match=words) as info:
        load_scenarios(p)
    assert info.value.line == line
    assert f"bad.scen:{line}:" in str(info.value)
