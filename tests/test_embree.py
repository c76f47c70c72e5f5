# SPDX-License-Identifier: MIT
"""Golden model against an independent oracle (Embree via embreex), FP 8/23.

Must show (issue 2): on every shared mesh and both procedural scenes at 256x144,
hit/miss agrees on >= 99.9% of primary rays, and where both hit, t agrees within
1e-4 relative on >= 99.9% of them.
"""
from __future__ import annotations

import numpy as np
import pytest

from model import bvh, render
from model.fp import FP32
from model.scene import load_scene
from model.traverse import traverse

from .conftest import ROOT, SHARED_MESHES, shared_scene_file

embreex = pytest.importorskip("embreex")
from embreex import rtcore_scene as rtcs  # noqa: E402
from embreex.mesh_construction import TriangleMesh  # noqa: E402

W, H = 256, 144


def embree_trace(tris: np.ndarray, org: np.ndarray, dirn: np.ndarray):
    s = rtcs.EmbreeScene()
    TriangleMesh(s, tris.astype(np.float32))
    r = s.run(org.astype(np.float32), dirn.astype(np.float32), output=1)
    return r["primID"].astype(np.int64), r["tfar"].astype(np.float64)


def agreement(spec):
    scene = bvh.build_scene(spec.tris, FP32, spec.bvh)
    rays, _, _ = render.camera_rays(spec, FP32)
    res = traverse("two", scene, rays, workers=2)
    # Embree sees the same format-rounded vertices the model traces
    tris = np.empty_like(scene.tris)
    tris[scene.prim_id] = scene.tris
    prim, t = embree_trace(tris, rays.org, rays.dir)
    e_hit = prim >= 0
    hit_agree = np.mean(e_hit == res.hit)
    both = e_hit & res.hit
    rel = np.abs(res.t[both] - t[both]) / np.maximum(np.abs(t[both]), 1e-30)
    t_agree = np.mean(rel <= 1e-4) if both.any() else 1.0
    prim_agree = np.mean(prim[both] == res.prim[both]) if both.any() else 1.0
    return hit_agree, t_agree, prim_agree, int(both.sum())


def _report(name, ha, ta, pa, n):
    print(f"\n{name}: hit/miss agree {100 * ha:.3f}%, t within 1e-4 {100 * ta:.3f}% "
          f"of {n} both-hit rays, same primitive {100 * pa:.3f}%")


@pytest.mark.parametrize("name", sorted(SHARED_MESHES))
def test_shared_mesh_vs_embree(name, tmp_path):
    spec = load_scene(shared_scene_file(tmp_path, name, W, H))
    ha, ta, pa, n = agreement(spec)
    _report(name, ha, ta, pa, n)
    assert n > 0.01 * W * H, "camera sees almost nothing: the test would be vacuous"
    assert ha >= 0.999
    assert ta >= 0.999


@pytest.mark.parametrize("name", ["forest", "car"])
def test_procedural_vs_embree(name):
    spec = load_scene(ROOT / "scenes" / f"{name}.toml", W, H)
    ha, ta, pa, n = agreement(spec)
    _report(name, ha, ta, pa, n)
    assert n > 0.1 * W * H
    assert ha >= 0.999
    assert ta >= 0.999
