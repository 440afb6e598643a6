"""The README's section: update_readme replaces only the marked block, and the README's block
is the rendering of docs/reproduction.json."""

import json
import math

import pytest

from improved_astar.bench.readme_section import (
    README_BEGIN,
    README_END,
    readme_block,
    readme_section,
    update_readme,
)
from tests.bench.conftest import REPO


def test_update_readme_replaces_only_the_marked_block(reproduction, tmp_path):
    out, _ = reproduction
    numbers = json.loads((out / "numbers.json").read_text())
    readme = tmp_path / "README.md"
    readme.write_text(f"# x\n\nbefore\n{README_BEGIN}\nold text\n{README_END}\nafter\n")
    update_readme(readme, numbers, tmp_path / "numbers.json")
    text = readme.read_text()
    assert text.startswith("# x\n\nbefore\n") and text.endswith(f"{README_END}\nafter\n")
    assert "old text" not in text and readme_block(readme) == readme_section(numbers)
    assert json.loads((tmp_path / "numbers.json").read_text()) == json.loads(
        json.dumps(numbers))
    readme.write_text("no markers\n")
    with pytest.raises(ValueError, match="reproduce:begin"):
        update_readme(readme, numbers, tmp_path / "numbers.json")


def test_the_readme_section_is_the_last_runs_rendering():
    """README.md's "Where we agree with the paper" is readme_section() of
    docs/reproduction.json, which `improved-astar reproduce --update-readme` wrote."""
    numbers = json.loads((REPO / "docs" / "reproduction.json").read_text(encoding="utf-8"))
    assert readme_block(REPO / "README.md") == readme_section(numbers)
    assert numbers["run"]["maps"] >= 500 and math.isfinite(numbers["run"]["elapsed_s"])
