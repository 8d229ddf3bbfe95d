"""The runnable examples of docs/python.md, executed: every ```python block,
in order, in one namespace (so later blocks may use earlier names), each one
asserting what it shows."""

from __future__ import annotations

import os
import pathlib
import re

import pytest

DOC = pathlib.Path(__file__).resolve().parents[3] / "docs" / "python.md"


def blocks():
    text = DOC.read_text()
    return re.findall(r"```python\n(.*?)```", text, flags=re.S)


def test_the_document_has_examples():
    assert len(blocks()) >= 5


def test_every_example_runs(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    namespace = {}
    for k, code in enumerate(blocks()):
        if "makehuman" in code and not os.environ.get("LIE_SHAPES_DATA"):
            from conftest import data_folder

            data_folder()  # skips (or fails under LIE_SHAPES_REQUIRE_DATA=1)
        try:
            exec(compile(code, f"docs/python.md example {k + 1}", "exec"), namespace)
        except Exception as error:  # pragma: no cover - the failure is the report
            pytest.fail(f"docs/python.md example {k + 1} failed: {error!r}\n{code}")
