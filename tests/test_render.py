# SPDX-License-Identifier: MIT
"""Ray generation per effect (only the rays the scene calls for) and the sim outputs."""
from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
from PIL import Image

from model import bvh, render
from model.fp import FP32
from model.rays import ANY, CLOSEST
from model.scene import load_scene
from model.traverse import traverse

from .conftest import ROOT


def frame_of(path, w=48, h=32):
    spec = load_scene(path, w, h)
    scene = bvh.build_scene(spec.tris, FP32, spec.bvh)
    kinds = {}

    def tracer(rays, kind):
        kinds.setdefault(kind, []).append(rays.kind.copy())
        return traverse("two", scene, rays)

    return spec, render.render(spec, FP32, tracer), kinds


def scene_file(tmp_path, lights=0, reflect=0.0, depth=0):
    text = '[mesh]\ngenerator = "spheres"\n[camera]\neye = [0, 2.2, 5.5]\nlook_at = [0, 0.5, 0]\n'
    for i in range(lights):
        text += f"[[light]]\nposition = [{3 + i}, 6, 4]\n"
    text += f'[[material]]\nname = "mirror"\ncolor = [1, 1, 1]\nreflect = {reflect}\n'
    text += f"[render]\nmax_depth = {depth}\n"
    p = tmp_path / "s.toml"
    p.write_text(text)
    return p


def test_primary_only_without_lights_or_mirrors(tmp_path):
    spec, fr, kinds = frame_of(scene_file(tmp_path))
    assert list(kinds) == ["primary"]
    assert fr.rays_by_kind == {"primary": 48 * 32}
    assert np.all(kinds["primary"][0] == CLOSEST)


def test_shadow_rays_one_per_light_per_primary_hit(tmp_path):
    spec, fr, kinds = frame_of(scene_file(tmp_path, lights=2))
    hits = int(fr.primary.hit.sum())
    assert hits > 0
    assert fr.rays_by_kind["shadow"] == 2 * hits
    assert np.all(kinds["shadow"][0] == ANY)
    assert "reflection" not in kinds


def test_reflection_rays_only_for_reflective_materials_to_depth(tmp_path):
    _, fr0, k0 = frame_of(scene_file(tmp_path, reflect=0.5, depth=0))
    assert "reflection" not in k0  # reflective, but the scene asks for no bounces
    spec, fr, kinds = frame_of(scene_file(tmp_path, reflect=0.5, depth=1))
    mirror = [i for i, m in enumerate(spec.materials) if m.name == "mirror"][0]
    prim = fr.primary.prim[fr.primary.hit]
    expected = int(np.sum(spec.mat[prim] == mirror))
    assert expected > 0 and fr.rays_by_kind["reflection"] == expected
    _, fr2, k2 = frame_of(scene_file(tmp_path, reflect=0.5, depth=3))
    assert len(k2["reflection"]) >= 1
    assert fr2.rays_by_kind["reflection"] >= expected


def test_make_sim_outputs(tmp_path):
    out = tmp_path / "out"
    r = subprocess.run([sys.executable, "-m", "model", "sim", "--res", "40x24", "--out", str(out)],
                       cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert "scene spheres" in r.stdout and "report.json" in r.stdout
    rep = json.loads((out / "report.json").read_text())
    for key in ("scene", "arch", "resolution", "rays", "cycles", "clock_mhz", "mrps", "mismatches",
                "counters", "passes_by_state", "bounds", "wall_s"):
        assert key in rep, key
    assert rep["resolution"] == "40x24" and rep["rays"]["primary"] == 960
    assert rep["rays"]["shadow"] > 0 and rep["rays"]["reflection"] > 0
    h = np.load(out / "hits.npz")
    assert set(h.files) == {"origin", "direction", "prim_id", "t", "u", "v"}
    assert h["prim_id"].shape == (960,) and h["origin"].shape == (960, 3)
    assert np.all((h["prim_id"] >= 0) == np.isfinite(h["t"]))
    # pixel order: the top row looks at the sky, the bottom row at the floor
    assert np.all(h["prim_id"][:40] == -1) and np.all(h["prim_id"][-40:] >= 0)
    img = Image.open(out / "image.png")
    assert img.size == (40, 24)
