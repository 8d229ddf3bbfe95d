"""The MakeHuman population and poser of the lie-bodies program, for test
data: the CC0 assets are read from a folder (``LIE_SHAPES_DATA`` by
default)."""

from __future__ import annotations

import os
from typing import Optional

from ._native import GeneratedBodies, MakeHumanAssets, MakeHumanRig

Assets = MakeHumanAssets
Rig = MakeHumanRig


def data_folder(path: Optional[str] = None) -> str:
    """The asset folder: ``path``, else ``$LIE_SHAPES_DATA``; a
    FileNotFoundError says how to get the assets when neither exists."""
    folder = path or os.environ.get("LIE_SHAPES_DATA")
    if not folder or not os.path.isdir(folder):
        raise FileNotFoundError(
            "the MakeHuman assets were not found: pass their folder or set LIE_SHAPES_DATA "
            "(scripts/fetch-assets.sh assembles them)"
        )
    return folder


def load_assets(path: Optional[str] = None) -> Assets:
    """The assets of ``data_folder(path)``."""
    return Assets.load(data_folder(path))


def load_rig(path: Optional[str] = None) -> Rig:
    """The MPFB2 rig of ``data_folder(path)``."""
    return Rig.load(data_folder(path))


__all__ = ["Assets", "GeneratedBodies", "Rig", "data_folder", "load_assets", "load_rig"]
