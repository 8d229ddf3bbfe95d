"""Shared fixtures: the MakeHuman data (skipped with a clear message when
missing, a failure under LIE_SHAPES_REQUIRE_DATA=1) and the lie-bodies
program."""

from __future__ import annotations

import os
import pathlib
import shutil
import sys

import pytest

sys.path.insert(0, str(pathlib.Path(__file__).parent))

SKIPPED = "SKIPPED: this test needs the MakeHuman data (set LIE_SHAPES_DATA to the CC0 asset folder)"


def data_folder() -> pathlib.Path:
    """The MakeHuman asset folder, or a skip (a failure where the data is
    required)."""
    folder = os.environ.get("LIE_SHAPES_DATA")
    if folder:
        root = pathlib.Path(folder)
        if (root / "base.obj").is_file() or (root / "3dobjs" / "base.obj").is_file():
            return root
    if os.environ.get("LIE_SHAPES_REQUIRE_DATA") == "1":
        pytest.fail(f"{SKIPPED}; LIE_SHAPES_REQUIRE_DATA=1 makes it a failure (LIE_SHAPES_DATA={folder!r})")
    pytest.skip(SKIPPED)


@pytest.fixture(scope="session")
def data() -> pathlib.Path:
    return data_folder()


@pytest.fixture(scope="session")
def lie_bodies() -> str:
    """The lie-bodies program: $LIE_BODIES, else on PATH, else the workspace's
    release build. A failure where the data is required (CI builds it), a
    skip otherwise."""
    candidates = [os.environ.get("LIE_BODIES"), shutil.which("lie-bodies")]
    target = os.environ.get("CARGO_TARGET_DIR")
    repository = pathlib.Path(__file__).resolve().parents[3]
    for folder in [target, repository / "target"]:
        if folder:
            candidates.append(str(pathlib.Path(folder) / "release" / "lie-bodies"))
    for candidate in candidates:
        if candidate and os.path.isfile(candidate) and os.access(candidate, os.X_OK):
            return candidate
    message = "the lie-bodies program was not found (set LIE_BODIES, or build it: cargo build --release -p lie-shapes)"
    if os.environ.get("LIE_SHAPES_REQUIRE_DATA") == "1":
        pytest.fail(message)
    pytest.skip(message)
