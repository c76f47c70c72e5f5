# SPDX-License-Identifier: MIT
"""Scene files, mesh loading, procedural generators and bad-input messages."""
from __future__ import annotations

import struct
import subprocess
import sys

import numpy as np
import pytest

from model import procedural
from model.scene import SceneError, load_obj, load_scene

from .conftest import ROOT, SHARED


def write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return p


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "model", *args], cwd=ROOT, capture_output=True,
                          text=True, timeout=300)


def scene_with_mesh(tmp_path, mesh_name):
    return write(tmp_path, "s.toml", f'[mesh]\npath = "{mesh_name}"\n')


BAD = {
    "missing_path": (lambda t: scene_with_mesh(t, "nope.obj"), "nope.obj: no such file"),
    "empty_obj": (lambda t: (write(t, "e.obj", "# nothing\n"), scene_with_mesh(t, "e.obj"))[1],
                  "e.obj: no triangles"),
    "malformed_obj": (lambda t: (write(t, "m.obj", "v 1 2\nf 1 2 3\n"), scene_with_mesh(t, "m.obj"))[1],
                      "m.obj:1: malformed vertex line"),
    "bad_index": (lambda t: (write(t, "i.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n"),
                             scene_with_mesh(t, "i.obj"))[1], "face index 9 out of range"),
    "nan_vertex": (lambda t: (write(t, "n.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n"),
                              scene_with_mesh(t, "n.obj"))[1], "NaN or infinite vertex"),
    "bad_ply": (lambda t: (write(t, "b.ply", "ply\nformat ascii 1.0\nelement vertex 3\ngarbage\n"),
                           scene_with_mesh(t, "b.ply"))[1], "b.ply: "),
    "empty_stl": (lambda t: ((t / "z.stl").write_bytes(b"\0" * 80 + struct.pack("<I", 0)),
                             scene_with_mesh(t, "z.stl"))[1], "z.stl: "),
    "unknown_ext": (lambda t: (write(t, "x.dae", "x"), scene_with_mesh(t, "x.dae"))[1],
                    "unknown mesh format '.dae'"),
    "unknown_key": (lambda t: write(t, "s.toml", '[mesh]\ngenerator = "cube"\ncolour = 1\n'),
                    "unknown key 'colour' in [mesh]"),
    "unknown_section": (lambda t: write(t, "s.toml", '[mesh]\ngenerator = "cube"\n[lense]\n'),
                        "unknown section [lense]"),
    "ill_typed": (lambda t: write(t, "s.toml", '[mesh]\ngenerator = "cube"\n[image]\nwidth = "64"\n'),
                  "[image] width must be an integer"),
    "bad_vec": (lambda t: write(t, "s.toml", '[mesh]\ngenerator = "cube"\n[camera]\neye = [1, 2]\n'),
                "[camera] eye must be an array of 3 numbers"),
    "not_toml": (lambda t: write(t, "s.toml", "[mesh\n"), "not valid TOML"),
    "no_mesh": (lambda t: write(t, "s.toml", "[image]\nwidth = 8\n"), "missing [mesh] section"),
    "unknown_generator": (lambda t: write(t, "s.toml", '[mesh]\ngenerator = "dragon"\n'),
                          "unknown generator 'dragon'"),
    "bad_param": (lambda t: write(t, "s.toml", '[mesh]\ngenerator = "cube"\nparams = { edge = 2 }\n'),
                  "[mesh.params] for 'cube'"),
    "missing_scene": (lambda t: t / "absent.toml", "absent.toml: no such scene file"),
    "bad_spatial": (lambda t: write(t, "s.toml", '[mesh]\ngenerator = "cube"\n[bvh]\nspatial = 9\n'),
                    "[bvh] spatial=9.0: must be in 0..4"),
    "bad_pass_cost": (lambda t: write(t, "s.toml", '[mesh]\ngenerator = "cube"\n[bvh]\npass_cost = -1\n'),
                      "[bvh] pass_cost=-1.0: must be a number >= 0"),
    "ill_typed_bool": (lambda t: write(t, "s.toml", '[mesh]\ngenerator = "cube"\n[bvh]\ndrop_degenerate = 1\n'),
                       "[bvh] drop_degenerate must be a boolean"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_input_one_clear_line(case, tmp_path):
    make, expected = BAD[case]
    path = make(tmp_path)
    with pytest.raises(SceneError) as e:
        load_scene(path)
    msg = str(e.value)
    assert expected in msg, msg
    assert "\n" not in msg
    assert msg.startswith(str(tmp_path)), "the message must name the offending file"


@pytest.mark.parametrize("case", ["missing_path", "unknown_key", "nan_vertex"])
def test_cli_bad_input_exit_code_and_single_line(case, tmp_path):
    make, expected = BAD[case]
    path = make(tmp_path)
    out = tmp_path / "out"
    r = run_cli("sim", "--scene", str(path), "--out", str(out), "--quiet")
    assert r.returncode == 2
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: ") and expected in lines[0], r.stderr
    assert "Traceback" not in r.stderr
    assert not out.exists()  # nothing written on bad input


@pytest.mark.parametrize("args,expected", [
    (["--res", "64by64"], "RES='64by64'"),
    (["--format", "fp32"], "EXP_W/MAN_W"),
    (["--format", "12/20"], "EXP_W=12"),
    (["--box-format", "5/1x"], "BOX_FORMAT='5/1x'"),
    (["--box-format", "9/30"], "BOX_FORMAT='9/30': MAN_W=30"),
    (["--stack-depth", "0"], "STACK_DEPTH=0"),
    (["--storage", "tight"], "--storage"),
    (["--bvh", "spatial"], "BVH='spatial': 'spatial' is not key=value"),
    (["--bvh", "bins=8"], "BVH='bins=8': unknown option 'bins'"),
    (["--bvh", "spatial=7"], "BVH='spatial=7': spatial=7.0: must be in 0..4"),
])
def test_cli_bad_parameters(args, expected, tmp_path):
    r = run_cli("sim", "--out", str(tmp_path / "o"), "--quiet", *args)
    assert r.returncode == 2 and expected in r.stderr and "Traceback" not in r.stderr


def test_packed_storage_refuses_a_leaf_its_counts_cannot_hold(tmp_path):
    """8 coincident triangles cannot be split: a leaf of 8, beyond the packed node's
    3-bit counts; one clear line, nothing written."""
    write(tmp_path, "m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n" + "f 1 2 3\n" * 8)
    path = write(tmp_path, "s.toml", '[mesh]\npath = "m.obj"\n[bvh]\nleaf_size = 8\n')
    out = tmp_path / "out"
    r = run_cli("sim", "--scene", str(path), "--out", str(out), "--quiet", "--storage", "packed")
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert r.returncode == 2 and len(lines) == 1 and "a leaf of 8 triangles" in lines[0], r.stderr
    assert not out.exists()
    assert run_cli("sim", "--scene", str(path), "--out", str(out), "--quiet").returncode == 0


def test_obj_relative_indices_and_quads(tmp_path):
    p = write(tmp_path, "q.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf -4/1/1 -3/2/2 -2 -1\n")
    tris = load_obj(p)
    assert tris.shape == (2, 3, 3)
    assert np.array_equal(tris[1], [[0, 0, 0], [1, 1, 0], [0, 1, 0]])


@pytest.mark.skipif(not SHARED.is_dir(), reason="shared scenes absent")
def test_cornell_original_bbox_matches_manifest(tmp_path):
    """trimesh 5.2 misreads this file's relative indices; our OBJ reader does not."""
    tris = load_obj(SHARED / "cornell-box" / "CornellBox-Original.obj")
    assert len(tris) == 36
    v = tris.reshape(-1, 3)
    assert np.allclose(v.min(0), [-1.02, 0, -1.04], atol=0.01)
    assert np.allclose(v.max(0), [1.00, 1.99, 0.99], atol=0.01)


@pytest.mark.skipif(not SHARED.is_dir(), reason="shared scenes absent")
@pytest.mark.parametrize("rel,count", [("bunny/bunny.ply", 16301), ("teapot/teapot.obj", 6320),
                                       ("featuretype/featuretype.STL", 3476),
                                       ("sibenik/sibenik.obj", 75284), ("sponza/*.obj", 262205)])
def test_shared_triangle_counts(rel, count, tmp_path):
    spec = load_scene(scene_with_mesh(tmp_path, str(SHARED / rel)))
    assert len(spec.tris) == count


def test_procedural_sizes_and_determinism():
    f, fm = procedural.forest()
    c, cm = procedural.car()
    assert 165_000 <= len(f) <= 185_000
    assert 200_000 <= len(c) <= 220_000
    f2, _ = procedural.forest()
    assert np.array_equal(f, f2)
    f3, _ = procedural.forest(seed=2)
    assert not np.array_equal(f, f3)
    assert set(fm) == {"ground", "bark", "leaf", "figure"}
    assert np.all(np.isfinite(f)) and np.all(np.isfinite(c))


def test_shipped_scenes_load():
    for p in sorted((ROOT / "scenes").glob("*.toml")):
        spec = load_scene(p)
        assert len(spec.tris) > 0 and spec.width > 0
    forest = load_scene(ROOT / "scenes" / "forest.toml")
    car = load_scene(ROOT / "scenes" / "car.toml")
    assert len(forest.lights) == 2 and len(car.lights) == 1


def test_shared_scene_file(tmp_path):
    from model.scene import shared_scene_file
    with pytest.raises(SceneError, match="the shared scenes folder .* is absent"):
        shared_scene_file("bunny", tmp_path, shared=tmp_path / "nowhere")
    if not SHARED.is_dir():
        pytest.skip(f"shared scenes folder {SHARED} is absent")
    path = shared_scene_file("bunny", tmp_path / "s", 16, 8)
    assert path == tmp_path / "s" / "bunny.toml"
    spec = load_scene(path)
    assert (spec.width, spec.height) == (16, 8) and len(spec.lights) == 1
    with pytest.raises(SceneError, match="unknown"):
        shared_scene_file("dragon", tmp_path)
