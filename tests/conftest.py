"""Shared helpers: the third-party meshes in ../shared/scenes and scene builders."""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
SHARED = Path(os.environ.get("TNI_SHARED_SCENES", ROOT.parent / "shared" / "scenes"))
SEED = int(os.environ.get("SEED", "1"))

# name -> mesh path (glob allowed) relative to SHARED
SHARED_MESHES = {
    "bunny": "bunny/bunny.ply",
    "sponza": "sponza/*.obj",
    "cornell-original": "cornell-box/CornellBox-Original.obj",
    "cornell-max2obj": "cornell-box/CornellBox.obj",
    "teapot": "teapot/teapot.obj",
    "featuretype": "featuretype/featuretype.STL",
    "counter": "counter/counter.unitsmm.STL",
    "armadillo": "armadillo/armadillo.ply",
    "sibenik": "sibenik/sibenik.obj",
}


def pytest_report_header(config):
    return [f"SEED={SEED} (set SEED=... to replay)",
            f"shared scenes: {SHARED if SHARED.is_dir() else 'absent (tests that need them skip)'}"]


def shared_scene_file(tmp_path: Path, name: str, width: int, height: int, lights: int = 0) -> Path:
    if not SHARED.is_dir():
        pytest.skip(f"shared scenes folder {SHARED} is absent")
    rel = SHARED_MESHES[name]
    text = f'[scene]\nname = "{name}"\n[mesh]\npath = "{SHARED / rel}"\n' \
           f"[image]\nwidth = {width}\nheight = {height}\n"
    for i in range(lights):
        text += "[[light]]\nposition = [%g, %g, %g]\n" % (1e3 * (i + 1), 2e3, 1.5e3)
    p = tmp_path / f"{name}.toml"
    p.write_text(text)
    return p


@pytest.fixture
def rng():
    return np.random.default_rng(SEED)
