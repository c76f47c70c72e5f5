# SPDX-License-Identifier: MIT
"""The FP64 reference (model/reference.py): equal to a brute-force search, watertight
on closed meshes through their vertices and edges, ties to the least primitive id,
and the measure it gives of the formats the unit runs."""
from __future__ import annotations

import json
import subprocess
import sys
import time

import numpy as np
import pytest

from model import bvh, fp, procedural, render
from model.fp import FP32, Format
from model.geometry import Numerics
from model.reference import Reference, compare, through_vertices_and_edges, watertight64
from model.scene import load_scene
from model.traverse import traverse

from .conftest import ROOT


def brute_force(tris, org, dirn, tmin, tmax):
    """Every ray against every triangle: (hit, t, prim) by the reference's rules."""
    n, m = len(org), len(tris)
    ray = np.repeat(np.arange(n), m)
    tri = np.tile(np.arange(m), n)
    ok, t = watertight64(org[ray], dirn[ray], tris[tri, 0], tris[tri, 1], tris[tri, 2])
    ok &= (t >= tmin) & (t <= tmax)
    t = np.where(ok, t, np.inf).reshape(n, m)
    best = np.argmin(t, axis=1)          # argmin takes the first, the least id, on ties
    hit = np.isfinite(t[np.arange(n), best])
    return hit, np.where(hit, t[np.arange(n), best], np.inf), np.where(hit, best, -1)


def test_equal_to_brute_force():
    rng = np.random.default_rng(7)
    tris, _ = procedural.random_tris(seed=3, n=400)
    org = rng.uniform(-12, 12, (1500, 3))
    # most rays aimed at a triangle (through overlapping ones behind it), some anywhere
    aim = tris[rng.integers(0, len(tris), 1500)].mean(axis=1) + rng.normal(0, 0.3, (1500, 3))
    dirn = np.where(np.arange(1500)[:, None] < 1200, aim - org, rng.normal(size=(1500, 3)))
    dirn[:100, 1] = 0.0                  # axis-parallel rays: d components of 0
    dirn[100:150, :2] = 0.0
    truth = Reference(tris, leaf_size=3).trace(org, dirn, 0.0, np.inf)
    hit, t, prim = brute_force(tris, org, dirn, 0.0, np.inf)
    assert hit.sum() > 300, "too few hits to test anything"
    assert np.array_equal(truth.hit, hit)
    assert np.array_equal(truth.prim, prim)
    assert np.array_equal(truth.t, t)


@pytest.mark.parametrize("mesh", ["sphere", "box"])
def test_closed_mesh_through_every_vertex_and_edge_never_leaks(mesh):
    # the sphere rounded to FP32: in float64 its pole vertices differ by an ulp from
    # one u to the next (sin(pi) is 1.2e-16), which leaves real slits between the
    # pole triangles; rounded, they are one point and the mesh is closed
    tris = fp.quantize(procedural.sphere((0.3, -0.2, 0.1), 2.0, 16, 8), FP32) if mesh == "sphere" else \
        procedural.box((-1.0, -0.5, -2.0), (1.5, 0.75, 1.0))
    center = tris.reshape(-1, 3).mean(axis=0)
    # from inside: at every vertex and every edge's midpoint (a ray through a shared
    # edge or vertex, the case a non-watertight test can lose)
    aims = through_vertices_and_edges(tris)
    truth = Reference(tris).trace(np.broadcast_to(center, aims.shape), aims - center)
    assert truth.hit.all(), f"{(~truth.hit).sum()} of {len(aims)} rays left the closed {mesh}"
    # and from outside, through the same points toward the centre
    org = center + 3.0 * (aims - center)
    truth = Reference(tris).trace(org, center - org)
    assert truth.hit.all(), f"{(~truth.hit).sum()} of {len(aims)} rays passed through the closed {mesh}"


def test_shared_edge_tie_goes_to_the_least_primitive_id():
    # two triangles sharing the edge x = 0 in the plane z = 0; a ray down through the edge
    a = np.array([[0.0, -1.0, 0.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])
    b = np.array([[0.0, 1.0, 0.0], [0.0, -1.0, 0.0], [1.0, 0.0, 0.0]])
    for order in ([a, b], [b, a]):
        truth = Reference(np.stack(order), prim_id=np.array([5, 2])).trace(
            np.array([[0.0, 0.25, 1.0]]), np.array([[0.0, 0.0, -1.0]]))
        assert truth.hit[0] and truth.t[0] == 1.0 and truth.prim[0] == 2


def test_bad_scene_is_one_clear_error():
    with pytest.raises(ValueError, match="not finite"):
        Reference(np.array([[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, np.nan, 0.0]]]))
    with pytest.raises(ValueError, match=r"shape \(n, 3, 3\)"):
        Reference(np.zeros((0, 3, 3)))


def test_formats_measured_against_the_truth():
    """The forest's primary rays at 128x72: FP32 as the baseline, FP 5/10 measurably
    worse (issue 13's first measure).  The bounds are the formats' own: t within
    16 unit roundoffs on 99% of the rays both hit."""
    spec = load_scene(ROOT / "scenes" / "forest.toml", 128, 72)
    truth = Reference(spec.tris).trace(*render.camera_rays64(spec))
    rows = {}
    for fmt in (FP32, Format(5, 10)):
        scene = bvh.build_scene(spec.tris, fmt, spec.bvh)
        rays, _, _ = render.camera_rays(spec, fmt)
        res = traverse("two", scene, rays, Numerics(fmt=fmt), workers=2)
        rows[fmt.name] = c = compare(truth, res.hit, res.t, res.prim)
        print(f"\n{fmt.name}: {c}")
    base, low = rows["8/23"], rows["5/10"]
    assert base["truth_hits"] > 5000
    assert base["false_misses"] + base["false_hits"] <= base["rays"] // 2000
    assert base["t_rel_p99"] <= 16 * FP32.eps
    assert low["t_rel_median"] > 100 * base["t_rel_median"]
    assert low["false_misses"] + low["false_hits"] + low["other_prim"] > \
        base["false_misses"] + base["false_hits"] + base["other_prim"]


def test_accuracy_sweep_writes_its_table(tmp_path, capsys):
    from model import accuracy
    assert accuracy.main(["--scenes", "default", "--res", "24x16", "--configs", "fp32,5/10-wt",
                          "--workers", "1", "--out", str(tmp_path)]) == 0
    rep = json.loads((tmp_path / "results.json").read_text())
    rows = {r["config"]: r for r in rep["rows"]}
    assert set(rows) == {"fp32", "5/10-wt"}
    base = rows["fp32"]
    assert base["primary"]["rays"] == 24 * 16 and base["primary"]["truth_hits"] > 0
    assert base["shadow"]["rays"] == base["primary"]["truth_hits"]      # one light
    assert rows["5/10-wt"]["numerics"] == {"fmt": "5/10", "box_fmt": "5/10", "box_rounding": "directed",
                                           "tri_test": "wt", "box_ulps": 2, "box_quant": 0}
    assert "| 5/10-wt | 5/10 | 5/10 | directed | 2 | wt |" in (tmp_path / "table.md").read_text()
    # every storage's bytes: packed halves 5/10's records, quantized needs quantized boxes
    st = rows["5/10-wt"]["storage"]
    assert st["packed"]["scene_bytes"] * 2 == st["full"]["scene_bytes"] and "error" in st["quantized"]
    assert rows["fp32"]["storage"]["packed"]["scene_bytes"] == rows["fp32"]["storage"]["full"]["scene_bytes"]
    # directed box rounding is conservative: no hit culled; the images cover the frame
    assert all(r["primary"]["culled"] == 0 for r in rows.values())
    assert all(r["image"]["pixels"] == 24 * 16 and 0 <= r["image"]["pixels_differing"] <= 24 * 16
               for r in rows.values())
    # the aimed rays: a fixed sample of vertices and edges, most of them hit
    assert all(r["aimed"]["rays"] == accuracy.AIMED and r["aimed"]["truth_hits"] > accuracy.AIMED // 4
               for r in rows.values())
    im = rows["5/10-wt"]["image"]
    assert (im["psnr_db"] is None) == (im["pixels_differing"] == 0)
    # the front: no run of it is beaten on both wrong answers and work by another run
    front = accuracy.pareto(rep["rows"])["default"]
    assert front and all(not (accuracy.wrong(o) <= accuracy.wrong(r) and accuracy.work(o) < accuracy.work(r))
                         for r in front for o in rep["rows"])
    assert f"| {front[0]['config']} | {accuracy.wrong(front[0])} |" in (tmp_path / "pareto.md").read_text()
    # the ROBUSTNESS cases per configuration (tests/test_robustness.py asserts which);
    # the hard case: no ray leaks out of the closed sphere with the watertight test,
    # Moller-Trumbore loses rays through edges and vertices
    rob = {r["config"]: r for r in rep["robustness"]}
    assert set(rob) == {"fp32", "5/10-wt"}
    leaks = {c: r["cases"]["T1-T2-T8"]["leaks"] for c, r in rob.items()}
    assert leaks["5/10-wt"] == {"0": 0, "1000": 0}            # 1e5 is beyond 5/10's range
    assert set(leaks["fp32"]) == {"0", "1000", "100000"} and leaks["fp32"]["0"] > 0
    assert "T1-T2-T8" in rob["fp32"]["wrong"] and "T1-T2-T8" not in rob["5/10-wt"]["wrong"]
    table = (tmp_path / "table.md").read_text()
    assert "| 5/10-wt | 0 | 0 | out of range |" in table and "## ROBUSTNESS.md's cases" in table
    # a rerun takes every row from the cache (no reference, no run), the same rows;
    # a new configuration runs alone beside them
    capsys.readouterr()
    assert accuracy.main(["--scenes", "default", "--res", "24x16", "--configs", "fp32,5/10-wt,box8/15",
                          "--workers", "1", "--out", str(tmp_path)]) == 0
    log = capsys.readouterr().out
    assert log.count("(cached)") == 4 and "reference" in log    # box8/15 needed the reference
    again = json.loads((tmp_path / "results.json").read_text())
    assert again["rows"][:2] == rep["rows"] and again["robustness"][:2] == rep["robustness"]
    assert [r["config"] for r in again["rows"]] == ["fp32", "5/10-wt", "box8/15"]
    assert accuracy.main(["--scenes", "default", "--res", "24x16", "--configs", "fp32",
                          "--workers", "1", "--out", str(tmp_path), "--fresh"]) == 0
    assert "(cached)" not in capsys.readouterr().out


def _without_seconds(rows):
    return [{k: v for k, v in r.items() if k != "seconds"} for r in rows]


def test_culled_counts_the_truth_hits_a_traversal_did_not_find():
    """accuracy.culled on a traversal's answer counts none; on an answer of no hits
    at all it counts every truth hit the configuration's triangle test accepts."""
    from model import accuracy
    spec = load_scene(ROOT / "scenes" / "default.toml", 32, 24)
    truth = Reference(spec.tris).trace(*render.camera_rays64(spec))
    num = Numerics()
    scene = bvh.build_scene(spec.tris, num.fmt, spec.bvh)
    rays, _, _ = render.camera_rays(spec, num.fmt)
    res = traverse("two", scene, rays, num)
    assert accuracy.culled(scene, rays, res, truth, num) == 0
    res.hit[:] = False
    n = accuracy.culled(scene, rays, res, truth, num)
    assert truth.hit.sum() > 100 and truth.hit.sum() - 3 <= n <= truth.hit.sum()


def test_accuracy_sweep_on_a_dask_cluster_equals_the_local_one(tmp_path):
    """The tiny sweep on a scheduler and two workers, each a process of its own
    (dask's command line), gives every row the in-process sweep gives."""
    pytest.importorskip("dask.distributed", reason="dask.distributed not installed (make setup)")
    from model import accuracy
    sched = tmp_path / "scheduler.json"
    procs = [subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
                               "--port", "0", "--dashboard-address", ":0", "--scheduler-file", str(sched)],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        for _ in range(300):
            if sched.exists() and sched.stat().st_size > 0:
                break
            time.sleep(0.1)
        assert sched.exists(), "the dask scheduler wrote no scheduler file in 30 s"
        procs.append(subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_worker", "--scheduler-file",
                                       str(sched), "--nworkers", "2", "--nthreads", "1", "--no-dashboard"],
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=ROOT))
        args = ["--scenes", "default", "--res", "24x16", "--configs", "fp32,5/10-wt"]
        assert accuracy.main(args + ["--scheduler", str(sched), "--out", str(tmp_path / "dask")]) == 0
    finally:
        for p in procs[::-1]:
            p.terminate()
        for p in procs[::-1]:
            p.wait(timeout=30)
    assert accuracy.main(args + ["--workers", "1", "--out", str(tmp_path / "local")]) == 0
    got, want = (json.loads((tmp_path / d / "results.json").read_text()) for d in ("dask", "local"))
    assert got["runner"].startswith("dask") and want["runner"].startswith("local")
    assert _without_seconds(got["rows"]) == _without_seconds(want["rows"]) and len(got["rows"]) == 2
    assert _without_seconds(got["robustness"]) == _without_seconds(want["robustness"])
    assert len(got["robustness"]) == 2
    assert (tmp_path / "dask" / "pareto.png").stat().st_size > 1000


def test_accuracy_unreachable_scheduler_is_one_clear_error(tmp_path):
    pytest.importorskip("dask.distributed", reason="dask.distributed not installed (make setup)")
    from model import accuracy
    with pytest.raises(SystemExit) as e:
        accuracy.DaskRunner("tcp://127.0.0.1:9", timeout=2.0)
    assert "--scheduler tcp://127.0.0.1:9: cannot reach a dask scheduler" in str(e.value)
    assert "\n" not in str(e.value)
    with pytest.raises(SystemExit, match="no such scheduler file"):
        accuracy.DaskRunner(str(tmp_path / "none.json"))


@pytest.mark.parametrize("args, message", [
    (["--configs", "fp32,fp16"], "unknown fp16"),
    (["--res", "12by4"], "RES='12by4'"),
    (["--scenes", "no-such-scene"], "scene 'no-such-scene'"),
    (["--rtl", "8x"], "--rtl: "),
    (["--rtl", "8x8", "--rtl-kinds", "primary,secondary"], "--rtl-kinds 'primary,secondary': expected some of"),
    (["--rtl", "8x8", "--rtl-scenes", "default,nowhere"], "--rtl-scenes: nowhere: not a scene of"),
    (["--rtl-jobs", "0"], "--rtl-jobs 0 is not a positive count"),
    (["--area", "--lib", "tsmc5"], "--lib 'tsmc5': expected one of"),
])
def test_accuracy_bad_input_is_one_clear_error(args, message, tmp_path):
    from model import accuracy
    with pytest.raises(SystemExit) as e:
        accuracy.main(args + ["--out", str(tmp_path)])
    assert message in str(e.value) and "\n" not in str(e.value)
    assert not (tmp_path / "results.json").exists()
