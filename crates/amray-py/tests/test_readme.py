"""The README's Python example, extracted from README.md and run (matplotlib's Agg
backend, in a temporary directory)."""

import os
import re

import pytest

from conftest import REPO

HEADING = "### Example"


def readme_example():
    text = (REPO / "README.md").read_text()
    python = text.index("\n## Python")
    start = text.index(HEADING, python)
    m = re.compile(r"```python\n(.*?)```", re.S).search(text, start)
    assert m, f"README.md: no ```python block under '{HEADING}' of '## Python'"
    return m.group(1)


def test_readme_example_runs(tmp_path, monkeypatch):
    pytest.importorskip("matplotlib")
    monkeypatch.setenv("MPLBACKEND", "Agg")
    monkeypatch.chdir(tmp_path)
    code = readme_example()
    exec(compile(code, "README.md", "exec"), {"__name__": "__readme__"})
    assert any(p.suffix == ".png" for p in tmp_path.iterdir()), os.listdir(tmp_path)
