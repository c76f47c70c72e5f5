# SPDX-License-Identifier: MIT
"""Scenes of any size, frames of any length (issue 16): the bench memory follows
the scene past the old 32 MiB, the streamed scoreboard gives the verdicts of a
whole-frame comparison at any chunk size, sizes beyond the RTL are refused up
front with one line, and the report's top-level figures are the RTL's."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from model import bvh, procedural
from model.layout import CLASSIC_NODE, TWO_NODE
from model.scene import SceneError, load_scene
from tb.common import sim
from tb.tni import policy
from tb.tni.host import BenchLimitError, RtlConfig, bench_sizes, run_rays
from tb.tni.test_tni import SEED, check, random_rays, random_scene

ROOT = Path(__file__).resolve().parents[2]
SHARED = Path(os.environ.get("TNI_SHARED_SCENES", ROOT.parent / "shared" / "scenes"))
needs_verilator = pytest.mark.skipif(not sim.have("verilator"), reason="verilator not available")


def _env():
    return dict(os.environ, PYTHONPATH=str(ROOT))


@needs_verilator
def test_memory_beyond_32_mib(tmp_path):
    """A 358K-triangle forest: its 36 MiB memory image gets a 64 MiB bench DRAM
    (beyond the old fixed 32 MiB), and rays hit triangles stored beyond 32 MiB."""
    tris = procedural.forest(seed=SEED, trees=110, leaves=3000)[0]
    scene = bvh.build_scene(tris)
    img = bvh.memory_image(scene)
    assert len(img.words) > 1 << 23
    # a small unit (one TRV, shallow pipelines): what is tested is the memory, and
    # this build is its own (the DRAM model's size is a build parameter)
    small = RtlConfig(n_trv=1, slots=16, box_stages=2, ist_stages=3)
    cfg = bench_sizes(small, len(img.words), 400)
    assert cfg.mem_words_log2 == 24
    rng = np.random.default_rng([SEED, 21])
    # rays from above into the tree crowns, and across the clearing
    o = np.column_stack([rng.uniform(-25, 25, 400), np.full(400, 30.0), rng.uniform(-25, 25, 400)])
    d = np.column_stack([rng.normal(0, 0.2, 400), -np.ones(400), rng.normal(0, 0.2, 400)])
    from model.rays import make_rays
    rays = make_rays(o, d)
    r = run_rays(scene, rays, cfg, tmp_path, image=img)
    check(r, "36 MiB scene")
    # where the hit triangles lie in memory
    pos = np.empty(len(scene.prim_id), dtype=np.int64)
    pos[scene.prim_id] = np.arange(len(scene.prim_id))
    addr = img.tri_base + 64 * pos[r.result.prim[r.result.hit]]
    assert (addr >= 32 << 20).sum() > 10, "no hit beyond 32 MiB"


def _tampered(img):
    """The same image with the root's left child box moved away (in both BVHs):
    the RTL then traverses differently from the model on the rays that entered it."""
    w = img.words.copy()
    far = np.float32(1e30).view(np.uint32)
    for f in ("lc_min_x", "lc_max_x"):
        w[img.two_base // 4 + TWO_NODE.field(f).word] = far
    for f in ("box_min_x", "box_max_x"):           # classic node 1: the root's left child
        w[img.classic_base // 4 + CLASSIC_NODE.words + CLASSIC_NODE.field(f).word] = far
    return bvh.MemoryImage(w, img.two_base, img.classic_base, img.tri_base)


@needs_verilator
@pytest.mark.parametrize("arch", ["two", "single"])
def test_chunked_checks_give_the_same_verdicts(arch, tmp_path):
    """The scoreboard with the model in 37-ray chunks (computed by the background
    process) and 53-record blocks gives the verdicts of one whole chunk: on a clean
    run, and on a run whose memory was tampered with (mismatches caught, the same
    rays named)."""
    rng = np.random.default_rng([SEED, 22])
    scene = random_scene(SEED + 22)
    rays = random_rays(rng, 500)
    cfg = RtlConfig(arch=arch)
    order = rng.permutation(len(rays))
    img = bvh.memory_image(scene)
    whole = run_rays(scene, rays, cfg, tmp_path / "whole", image=img, order=order,
                     chunk_rays=len(rays))
    small = run_rays(scene, rays, cfg, tmp_path / "small", image=img, order=order,
                     chunk_rays=37, block_records=53)
    check(whole, "one chunk")
    check(small, "37-ray chunks")
    assert small.trace_records == whole.trace_records > 0
    assert small.model.counters == whole.model.counters
    assert np.array_equal(small.model_steps, whole.model_steps)
    bad = _tampered(img)
    tw = run_rays(scene, rays, cfg, tmp_path / "tw", image=bad, order=order, chunk_rays=len(rays))
    ts = run_rays(scene, rays, cfg, tmp_path / "ts", image=bad, order=order, chunk_rays=37,
                  block_records=53)
    assert tw.trace_mismatches > 0, "the tampered memory was not caught"
    assert (ts.hit_mismatches, ts.trace_mismatches) == (tw.hit_mismatches, tw.trace_mismatches)
    assert np.array_equal(ts.bad_rays, tw.bad_rays)
    assert ts.first_mismatches == tw.first_mismatches
    assert any(" step " in m for m in ts.first_mismatches)


def test_bench_sizes_follow_the_scene():
    c = bench_sizes(RtlConfig(), 1000, 10)
    assert (c.mem_words_log2, c.max_rays_log2) == (23, 20)       # the shared default build
    c = bench_sizes(RtlConfig(), (1 << 25) + 1, 3_000_000)
    assert (c.mem_words_log2, c.max_rays_log2) == (26, 22)
    c = bench_sizes(RtlConfig(sim="icarus"), 5000, 100)
    assert (c.mem_words_log2, c.max_rays_log2) == (13, 7)
    with pytest.raises(BenchLimitError, match="4 GiB"):
        bench_sizes(RtlConfig(), (1 << 30) + 1, 10)
    with pytest.raises(BenchLimitError, match="does not fit"):
        bench_sizes(RtlConfig(mem_words_log2=16), 1 << 17, 10)
    assert bench_sizes(RtlConfig(), 5 << 22, 10).mem_words_log2 == 25
    # batches beyond the ray memory run in parts, in send order
    assert bench_sizes(RtlConfig(), 10, 1 << 26).max_rays_log2 == 24


def test_triangle_counts_without_generating():
    """The generators' counts from their parameters: what the up-front check uses."""
    for gen, params in (("forest", {}), ("forest", {"trees": 3, "leaves": 10, "ground": 5}),
                        ("car", {"body_u": 20, "body_v": 10, "wheel": 8, "ground": 4}),
                        ("spheres", {"res": 8}), ("cube", {}), ("random", {"n": 77})):
        assert procedural.COUNTS[gen](**params) == len(procedural.GENERATORS[gen](**params)[0])


def _one_error_line(p):
    lines = [ln for ln in p.stderr.splitlines() if ln.strip()]
    assert p.returncode == 2 and len(lines) == 1, p.stdout[-2000:] + p.stderr[-2000:]
    return lines[0]


def test_too_large_scenes_are_refused_up_front(tmp_path):
    """A procedural forest of 86 million triangles and a mesh file whose header
    declares 70 million: one error line, exit 2, before anything is generated,
    loaded or traced (no work directory appears)."""
    big = tmp_path / "big.toml"
    big.write_text('[mesh]\ngenerator = "forest"\n[mesh.params]\ntrees = 30000\n')
    out = tmp_path / "out"
    p = subprocess.run([sys.executable, "-m", "tb.tni.main", "--scene", str(big), "--out", str(out)],
                       cwd=ROOT, env=_env(), capture_output=True, text=True, timeout=600)
    line = _one_error_line(p)
    assert "86,1" in line and "triangles" in line and "4 GiB" in line, line
    assert not out.exists()
    stl = tmp_path / "huge.stl"
    stl.write_bytes(b"\0" * 80 + (70_000_000).to_bytes(4, "little") + b"\0" * 50)
    scene = tmp_path / "huge.toml"
    scene.write_text(f'[mesh]\npath = "{stl}"\n')
    p = subprocess.run([sys.executable, "-m", "tb.tni.main", "--scene", str(scene), "--out", str(out)],
                       cwd=ROOT, env=_env(), capture_output=True, text=True, timeout=600)
    assert "70,000,000 triangles" in _one_error_line(p)
    assert not out.exists()
    # the probe counts a glob of OBJ files too (a lower bound, by face lines)
    with pytest.raises(SceneError, match="more than the 3"):
        load_scene(ROOT / "scenes" / "forest.toml", max_triangles=3, limit_reason="test")


def test_node_and_image_limits_name_the_scene():
    spec = load_scene(ROOT / "scenes" / "default.toml", 8, 8)
    scene = bvh.build_scene(spec.tris)

    words = np.lib.stride_tricks.as_strided(np.zeros(1, np.uint32), ((1 << 30) + 64,), (0,))
    huge = bvh.MemoryImage(words, 0, 0, 0)            # 4 GiB and more, of no memory
    with pytest.raises(BenchLimitError, match=f"^{spec.name}: memory image of 4096 MiB"):
        policy.frame_sizes(RtlConfig(), spec, scene, huge)
    many = SimpleNamespace(classic=SimpleNamespace(n=policy.CLASSIC_NODES_MAX + 1))
    with pytest.raises(BenchLimitError, match="24-bit parent"):
        policy.check_nodes(spec, many)


@needs_verilator
def test_report_top_level_is_the_rtl(tmp_path):
    """One meaning per field: top-level and per-kind figures are the RTL's
    (utilisation = MRPS / tightest bound), the model's sit under "model"; the run
    reports its peak memory and disk; hits.npz holds the RTL's hits, equal to
    the model's (make model-sim) in pixel order."""
    out = tmp_path / "rtl"
    p = subprocess.run([sys.executable, "-m", "tb.tni.main", "--res", "16x12", "--out", str(out)],
                       cwd=ROOT, env=_env(), capture_output=True, text=True, timeout=1800)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    rep = json.loads((out / "report.json").read_text())
    for b in [rep, *rep["per_kind"].values()]:
        assert b["utilisation"] == pytest.approx(b["mrps"] / b["tightest_bound_mrps"], rel=1e-12)
        assert b["tightest_bound_mrps"] == min(v for v in b["bounds"].values() if v)
    assert set(rep["bounds"]) == {"trv_bound_mrps", "ist_bound_mrps", "dram_bound_mrps"}
    assert "uncached_dram_bound_mrps" in rep["model"]["bounds"]
    assert rep["counters"]["rays_done"] == rep["rays_total"]
    assert rep["model"]["counters"]["rays"] == rep["rays_total"]
    assert rep["resources"]["peak_rss_mb"]["host"] > 0
    assert rep["resources"]["disk_mb"]["bench_files"] > 0
    mod = tmp_path / "model"
    p = subprocess.run([sys.executable, "-m", "model", "sim", "--res", "16x12", "--out", str(mod),
                        "--quiet"], cwd=ROOT, env=_env(), capture_output=True, text=True,
                       timeout=600)
    assert p.returncode == 0, p.stderr[-2000:]
    a, b = np.load(out / "hits.npz"), np.load(mod / "hits.npz")
    assert sorted(a.files) == ["direction", "origin", "prim_id", "t", "u", "v"]
    assert len(a["t"]) == 16 * 12
    for k in a.files:
        assert np.array_equal(a[k], b[k]), k


@pytest.mark.skipif(not SHARED.is_dir(), reason="shared scenes folder is absent")
def test_interior_scene_combines_two_real_meshes():
    spec = load_scene(ROOT / "scenes" / "interior.toml", 8, 8)
    assert len(spec.tris) == 262_205 + 75_284
    assert {m.name for m in spec.materials} >= {"stone", "marble"}


@needs_verilator
def test_batches_beyond_the_ray_memory_run_in_parts(tmp_path):
    """A batch of 600 rays in parts of 256 (as a batch beyond the bench's ray memory
    runs): three runs, each consecutive in the send order, every hit and step
    checked, the hits merged back in ray order."""
    from model.traverse import traverse
    cfg = RtlConfig()
    rng = np.random.default_rng([SEED, 23])
    scene = random_scene(SEED + 23, n=600)
    rays = random_rays(rng, 600)
    order = rng.permutation(len(rays))
    res, runs = policy.run_batch(scene, rays, cfg, tmp_path, image=bvh.memory_image(scene),
                                 order=order, part_rays=256)
    assert [r.rays for r in runs] == [256, 256, 88]
    for r in runs:
        check(r, "part")
    want = traverse("two", scene, rays, cfg.numerics(), cfg.stack_depth)
    assert np.array_equal(res.hit, want.hit) and np.array_equal(res.prim, want.prim)
    assert np.array_equal(res.t[res.hit], want.t[want.hit])


# ------------------------------------------------ bench/scaling.py (issue 14)

def _scaling(*args, tmp_path):
    return subprocess.run([sys.executable, "bench/scaling.py", "--out", str(tmp_path), *args],
                          cwd=ROOT, env=_env(), capture_output=True, text=True, timeout=900)


def test_scaling_forests_have_the_counts_asked_for():
    """The scaled forests are within 0.5% of the count asked for, the default forest
    (scenes/forest.toml itself) at 175K, and their files generate that many."""
    sys.path.insert(0, str(ROOT / "bench"))
    import scaling
    assert scaling.forest_params(175e3) == {}
    for n in (10e3, 30e3, 100e3, 500e3, 1e6, 2e6):
        assert abs(procedural.COUNTS["forest"](**scaling.forest_params(n)) / n - 1) < 0.005, n
    assert scaling.slope([10, 100, 1000], [3, 300, 30000]) == pytest.approx(2.0)
    assert scaling.slope([10, 10], [1, 2]) is None


@pytest.mark.parametrize("args, message", [
    (["--tris", "1e3,ten"], "--tris '1e3,ten': expected a comma list"),
    (["--tris", "500"], "of at least 1000"),
    (["--tri-res", "64"], "--tri-res: RES='64': expected WIDTHxHEIGHT"),
    (["--res", "0x9"], "--res: RES='0x9': width and height must be >= 1"),
    (["--tris", "", "--res", ""], "nothing to run"),
    (["--tris", "1e11", "--res", ""], "forest-"),
])
def test_scaling_bad_input_is_one_line(args, message, tmp_path):
    line = _one_error_line(_scaling(*args, tmp_path=tmp_path))
    assert line.startswith("scaling: ") and message in line, line


@needs_verilator
def test_scaling_bench_runs_and_fits(tmp_path):
    """A tiny sweep through the RTL: every frame checked (0 mismatches), the
    figures and the fits in scaling.json, the table and the plot written; a rerun
    takes every point from the cache."""
    args = ["--tris", "10e3,20e3", "--tri-res", "32x18", "--res", "32x18,48x27"]
    p = _scaling(*args, tmp_path=tmp_path)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    rep = json.loads((tmp_path / "scaling.json").read_text())
    pts = rep["points"]
    assert [(q["sweep"], q["resolution"]) for q in pts] == [
        ("triangles", "32x18"), ("triangles", "32x18"), ("resolution", "32x18"), ("resolution", "48x27")]
    assert [q["triangles"] for q in pts] == [10011, 20098, 175380, 175380]
    assert all(q["mismatches"] == 0 and q["rays"] == int(q["resolution"].split("x")[0]) *
               int(q["resolution"].split("x")[1]) for q in pts)
    assert all(q["bvh_build_s"] > 0 and q["model_s"] > 0 and q["sim_wall_s"] > 0 and q["mrps"] > 0 for q in pts)
    grow = {(g["what"], g["against"]): g["exponent"] for g in rep["growth"]}
    assert 1.0 < grow["n log n itself", "n"] < 1.2
    assert grow["BVH build s", "n"] > 0.5          # a BVH of twice the triangles takes longer
    assert "| triangles | 10,011 | 32x18 |" in (tmp_path / "scaling.md").read_text()
    assert (tmp_path / "scaling.png").stat().st_size > 1000
    again = _scaling(*args, tmp_path=tmp_path)
    assert again.returncode == 0 and "through the RTL" in again.stdout
    assert json.loads((tmp_path / "scaling.json").read_text())["points"] == pts
