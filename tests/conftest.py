# SPDX-License-Identifier: MIT
"""Shared helpers: the third-party meshes in ../shared/scenes and scene builders."""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from model.scene import SHARED_MESHES, SHARED_SCENES, shared_scene_text  # noqa: F401  (re-exported to tests)

ROOT = Path(__file__).resolve().parent.parent
SHARED = Path(os.environ.get("TNI_SHARED_SCENES", SHARED_SCENES))
SEED = int(os.environ.get("SEED", "1"))


def pytest_report_header(config):
    return [f"SEED={SEED} (set SEED=... to replay)",
            f"shared scenes: {SHARED if SHARED.is_dir() else 'absent (tests that need them skip)'}"]


def shared_scene_file(tmp_path: Path, name: str, width: int, height: int, lights: int = 0) -> Path:
    if not SHARED.is_dir():
        pytest.skip(f"shared scenes folder {SHARED} is absent")
    p = tmp_path / f"{name}.toml"
    p.write_text(shared_scene_text(name, width, height, lights, SHARED))
    return p


@pytest.fixture
def rng():
    return np.random.default_rng(SEED)
