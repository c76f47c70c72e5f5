# SPDX-License-Identifier: MIT
"""The whole T&I unit (tni_top) against the golden model, hit for hit and step
for step, in both builds (ARCH two: the two-AABB TRV; single: the baseline):
random scenes, every STACK_DEPTH and N_TRV of interest, shadow rays, random
stalls and DRAM jitter, a reset in the middle of a frame, NaN/Inf rays, the
shared meshes, and `make sim` itself.  Every ray must come out exactly once."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from model import buses, bvh, procedural, render
from model import traverse as T
from model.geometry import BOX_RNE, WATERTIGHT
from model.rays import ANY, CLOSEST, Rays, make_rays
from model.scene import SHARED_MESHES, load_scene, shared_scene_text
from tb.common import sim
from tb.tni import policy
from tb.tni.check import compare, read_hits
from tb.tni.host import RtlConfig, run_rays
from tb.tni.policy import shadow_order, tile_order

ROOT = Path(__file__).resolve().parents[2]
SEED = int(os.environ.get("SEED", "1"))
SHARED = Path(os.environ.get("TNI_SHARED_SCENES", ROOT.parent / "shared" / "scenes"))

pytestmark = pytest.mark.skipif(not sim.have("verilator"), reason="verilator not available")


def random_scene(seed: int, n: int = 1500, spread: float = 8.0):
    tris = procedural.random_tris(seed=seed, n=n, spread=spread, size=0.6)[0]
    return bvh.build_scene(tris)


def random_rays(rng, n: int, spread: float = 10.0, any_frac: float = 0.3) -> Rays:
    """Rays from outside and inside the cloud, in every direction; some shadow rays
    with a finite tmax, some closest-hit rays with tmin > 0."""
    o = rng.uniform(-spread, spread, (n, 3))
    d = rng.normal(size=(n, 3))
    kind = np.where(rng.random(n) < any_frac, ANY, CLOSEST)
    tmax = np.where(kind == ANY, rng.uniform(0.5, 20.0, n), np.inf)
    tmin = np.where(rng.random(n) < 0.2, rng.uniform(0.0, 2.0, n), 0.0)
    return make_rays(o, d, tmin, tmax, kind)


def check(r, what=""):
    msg = "\n".join(r.first_mismatches)
    assert r.mismatches == 0, f"{what}: {r.hit_mismatches} hit and {r.trace_mismatches} trace " \
                              f"mismatches (seed {SEED}):\n{msg}"
    assert r.trace_checked
    assert r.counters["rays_done"] == r.rays
    assert sum(r.core_rays) == r.rays, f"{what}: the ray sources sent {r.core_rays}"


# (n_trv, stack_depth, slots, stall_seed, pipeline depths): the default build, a
# 1-deep stack on one TRV with a tiny ray buffer, and random stalls inside with a
# 2-deep stack on four TRVs behind 8-ray buffers, at other pipeline depths (a
# register at every cut of the box test, the short 3-stage IST of the first
# versions).  (Until 2026-12-18 the stalls, on two TRVs, and the depths, with a
# 4-deep stack and 16 slots, were two builds; one build each saves a Verilator
# compile of the T&I unit per architecture in make test.)  The stalled build also
# takes the latency options: node L1s whose hits pass their misses and an IST of
# two lanes, so that answers and results leave out of order under the stalls,
# and a memory port of 8 requests in flight that takes the triangle misses first;
# and its rays are dealt in blocks of 7 that never leave their TRV (the default
# build's blocks of 64 spill to a TRV with a quarter of its slots free).
BUILDS = {
    "default": dict(),
    "t1-d1-s4": dict(n_trv=1, stack_depth=1, slots=4),
    "t4-d2-s8-stall-deep": dict(n_trv=4, stack_depth=2, slots=8, stall_seed=7, box_stages=8, ist_stages=3,
                                l1t_ooo=1, ist_lanes=2, mem_outst=8, mem_ist_first=1, ray_block=7, ray_spill_div=0),
}


def dealt(n: int, cfg: RtlConfig) -> list[int]:
    """The rays each TRV takes of n when blocks of cfg.ray_block never spill: the
    blocks to the TRVs in turn."""
    block = np.arange(n) // cfg.ray_block % cfg.n_trv
    return np.bincount(block, minlength=cfg.n_trv).tolist()


ARCHS = list(buses.ARCHS)
# counters the RTL and the model both keep, per build: the step module's and the
# core's (rays_done is the RTL's alone)
SHARED_COUNTERS = {name: arch.counters + tuple(c for c in buses.CORE_COUNTERS if c != "rays_done")
                   for name, arch in buses.ARCHS.items()}


def random_case(arch: str, build: str):
    """(scene, rays, RtlConfig) of test_random_scene (also bench/cycle_table.py)."""
    cfg = RtlConfig(arch=arch, **BUILDS[build])
    if cfg.stall_seed:
        cfg.src_stall_pct, cfg.sink_stall_pct, cfg.dram_jit = 30, 30, 40
    rng = np.random.default_rng([SEED, cfg.stack_depth, cfg.n_trv])
    return random_scene(SEED + cfg.stack_depth), random_rays(rng, 600), cfg


def watertight_case(arch: str):
    """(scene, rays, RtlConfig) of the watertight IST at 5/10 (8/15 boxes):
    test_box_format_apart's, also bench/cycle_table.py's."""
    return box_format_case(arch, (8, 15), (5, 10), tri_test=WATERTIGHT)


@pytest.mark.parametrize("arch", ARCHS)
@pytest.mark.parametrize("build", sorted(BUILDS))
def test_random_scene(build, arch, tmp_path):
    scene, rays, cfg = random_case(arch, build)
    r = run_rays(scene, rays, cfg, tmp_path)
    check(r, build)
    assert sum(r.trv_rays) == r.rays and min(r.trv_rays) > 0, f"the TRVs took {r.trv_rays}"
    if cfg.ray_block and not cfg.ray_spill_div:
        assert r.trv_rays == dealt(r.rays, cfg), f"blocks of {cfg.ray_block}: the TRVs took {r.trv_rays}"
    c = r.counters
    print(f"\n{arch} {build}: {r.rays} rays, {r.cycles} cycles, {c['trv_passes']} passes "
          f"({c['bt_passes']} backtrack), {c['stack_drops']} drops, {c['tri_tests']} tri tests; "
          f"rays a TRV {r.trv_rays}")
    # the model agrees on every counter it shares with the RTL
    for k in SHARED_COUNTERS[arch]:
        assert c[k] == r.model.counters[k], k
    if cfg.stack_depth <= 2:
        assert c["stack_drops"] > 0 and c["bt_passes"] > 0, "the short stack never overflowed"
    assert r.result.hit.any() and not r.result.hit.all()


@pytest.mark.parametrize("arch", ARCHS)
def test_spatial_split_references(arch, tmp_path):
    """A BVH with spatial splits (triangles referenced from several leaves, each
    reference with its part's box) and SAH leaves through the default build:
    every hit and step as the model, the closest hits those of the plain build."""
    rng = np.random.default_rng(SEED)
    a = rng.uniform(-6, 6, (800, 3))
    d = rng.normal(0, 1, (800, 3))
    d *= rng.uniform(3, 9, (800, 1)) / np.linalg.norm(d, axis=1, keepdims=True)
    tris = np.stack([a, a + d, a + rng.normal(0, 0.05, (800, 3))], axis=1)   # long slivers
    scene = bvh.build_scene(tris, leaf_size=bvh.Build(spatial=0.5, pass_cost=1.0))
    assert len(scene.tris) > len(tris) + 10, "no triangle was split"
    rays = random_rays(rng, 500)
    r = run_rays(scene, rays, RtlConfig(arch=arch), tmp_path)
    check(r, f"spatial {arch}")
    plain = T.traverse(arch, bvh.build_scene(tris), rays)
    closest = rays.kind == CLOSEST
    assert np.array_equal(r.result.hit, plain.hit)
    assert np.array_equal(r.result.prim[closest], plain.prim[closest])
    assert r.counters["tri_tests"] < plain.counters["tri_tests"]


@pytest.mark.parametrize("arch", ARCHS)
def test_icarus_small(arch, tmp_path):
    if not sim.have("icarus"):
        pytest.skip("icarus not available")
    cfg = RtlConfig(arch=arch, sim="icarus", n_trv=2, stack_depth=2, slots=8, mem_words_log2=16,
                    max_rays_log2=8)
    rng = np.random.default_rng([SEED, 11])
    scene = random_scene(SEED + 11, n=200)
    r = run_rays(scene, random_rays(rng, 48), cfg, tmp_path)
    check(r, "icarus")


def box_format_case(arch: str, box: tuple[int, int], tri: tuple[int, int] = (8, 23),
                    storage: str = "full", box_quant: int = 0, **numerics):
    """(scene, rays, RtlConfig): node boxes and the box tests in their own format;
    numerics: more RtlConfig fields (tri_test, box_rounding, box_ulps)."""
    from model.fp import Format
    cfg = RtlConfig(arch=arch, fmt=Format(*tri), box_fmt=Format(*box), n_trv=2, slots=16,
                    storage=storage, box_quant=box_quant, **numerics)
    rng = np.random.default_rng([SEED, 14, *box])
    tris = procedural.random_tris(seed=SEED + 14, n=500, spread=6.0, size=0.7)[0]
    scene = bvh.build_scene(tris, cfg.fmt, box_fmt=cfg.box_fmt, storage=storage,
                            box_quant=box_quant)
    r = random_rays(rng, 500, spread=7.0)
    rays = make_rays(r.org, r.dir, r.tmin, r.tmax, r.kind, cfg.fmt, cfg.box_fmt)
    return scene, rays, cfg


# the two-AABB build of narrow boxes is test_box_tmax_rounds_up_into_the_box_format's
# (RNE boxes, BOX_ULPS 0), the baseline's keeps directed rounding; the wider boxes
# go with the other IST (watertight) at 5/10: one Verilator build per case
BOX_APART = {"box-5-10-tri-8-23": ((5, 10), (8, 23)), "box-8-15-tri-5-10-wt": ((8, 15), (5, 10))}


def box_apart_numerics(arch: str, case: str) -> dict:
    """The RtlConfig fields of a BOX_APART case beyond its formats (see above)."""
    if case.endswith("-wt"):
        return {"tri_test": WATERTIGHT}
    return {"box_rounding": BOX_RNE, "box_ulps": 0} if arch == "two" else {}


@pytest.mark.parametrize("arch", ARCHS)   # the paper-style build too: its buffers carry box-format fields
@pytest.mark.parametrize("case", list(BOX_APART))
def test_box_format_apart(arch, case, tmp_path):
    """BOX_FORMAT apart from the triangle format: narrower boxes (the hit's t rounded
    up into the box format as the box tests' tmax), and wider ones with the
    watertight IST at 5/10, hit for hit and step for step against the model."""
    box, tri = BOX_APART[case]
    scene, rays, cfg = box_format_case(arch, box, tri, **box_apart_numerics(arch, case))
    assert scene.bfmt != scene.fmt and not np.array_equal(rays.inv, 1.0 / rays.dir)
    r = run_rays(scene, rays, cfg, tmp_path)
    check(r, f"box {box} triangles {tri}")
    # closest hits moved tmax (so the rounded-up box tmax was used), shadow rays ended
    assert r.result.hit[rays.kind == CLOSEST].sum() > 50 and r.result.hit[rays.kind == ANY].any()


@pytest.mark.parametrize("arch, box, tri", [("two", (5, 10), (8, 15)), ("single", (5, 10), (8, 15)),
                                            ("paper", (5, 10), (8, 15)), ("two", (8, 23), (8, 23))],
                         ids=["box-5-10-tri-8-15-two", "box-5-10-tri-8-15-single", "box-5-10-tri-8-15-paper",
                              "fp32-two"])
def test_packed_storage(arch, box, tri, tmp_path):
    """STORAGE=packed: nodes and triangles at their formats' widths (5/10 boxes: a
    32-byte two-BVH node, two a line; 8/15 triangles: 32 bytes; FP32: 64-byte records
    in another order than full's), hit for hit and step for step, and the node and
    triangle fetches read the packed records (half the DRAM bytes; two-AABB, against
    the same rays in full storage).  A 2-deep stack
    overflows, so that rays climb through the narrow parent fields to the root's
    NULL."""
    from model import layout
    scene, rays, cfg = box_format_case(arch, box, tri, "packed")
    cfg.stack_depth = 2
    img = bvh.memory_image(scene)
    words = {"two_node": img.words_of(layout.TWO_NODE), "triangle": img.words_of(layout.TRIANGLE)}
    assert words == ({"two_node": 8, "triangle": 8} if box == (5, 10) else
                     {"two_node": 16, "triangle": 16})
    r = run_rays(scene, rays, cfg, tmp_path)
    check(r, f"packed, box {box} triangles {tri}")
    assert r.counters["stack_drops"] > 0 and r.counters["bt_passes"] > 0
    if box == (5, 10) and arch == "two":
        full_scene, _, full_cfg = box_format_case(arch, box, tri)
        full_cfg.stack_depth = 2
        full = run_rays(full_scene, rays, full_cfg, tmp_path / "full")
        check(full, "full")
        assert np.array_equal(full.result.prim, r.result.prim)
        print(f"\n{arch}: DRAM bytes full {full.dram_bytes:,} packed {r.dram_bytes:,}; "
              f"cycles {full.cycles:,} / {r.cycles:,}")
        assert r.dram_bytes < 0.75 * full.dram_bytes


@pytest.mark.parametrize("box, k", [((8, 15), 8), ((5, 10), 6)], ids=["box-8-15-q8", "box-5-10-q6"])
def test_quantized_nodes(box, k, tmp_path):
    """STORAGE=quantized: every two-BVH node's child boxes as k-bit counts on a grid
    of the node's own, 32 bytes a node; the TRV decodes them (tni_qbox_dec) into
    the box format, rounded outward, bit for bit as the model does, then tests
    them: every hit and every step against the model, a 2-deep stack climbing
    through the quantized nodes' parent fields."""
    from model import layout
    scene, rays, cfg = box_format_case("two", box, (8, 17), "quantized", k)
    cfg.stack_depth = 2
    img = bvh.memory_image(scene)
    assert img.words_of(layout.TWO_NODE) == 8 and scene.quant.q.max() == (1 << k) - 1
    plain = bvh.build_scene(scene.tris, scene.fmt, box_fmt=scene.box_fmt, prim_id=scene.prim_id)
    assert not np.array_equal(plain.two.lmin, scene.two.lmin)     # the grid moved boxes
    r = run_rays(scene, rays, cfg, tmp_path)
    check(r, f"quantized k={k}, box {box}")
    assert r.counters["stack_drops"] > 0 and r.result.hit[rays.kind == CLOSEST].sum() > 50


def test_box_tmax_rounds_up_into_the_box_format(tmp_path):
    """The hit's t becomes the box tests' and pops' tmax rounded up into the box
    format: on a grid of squares laid twice in one plane (the second half a square
    over), a hit leaves a leaf of the other layer whose entry is the hit's own
    distance, which a tmax rounded down would cull (RNE boxes, BOX_ULPS 0: no
    margin hides it); step for step against the model, which rounds up."""
    from model.fp import Format
    cfg = RtlConfig(box_fmt=Format(5, 10), **box_apart_numerics("two", "box-5-10-tri-8-23"), n_trv=2, slots=16)
    g = np.arange(16) * 0.25
    x, y = np.meshgrid(g, g)
    x, y, z = x.ravel(), y.ravel(), np.full(x.size, 3.3)
    a = np.stack([x, y, z], 1)
    b, c, d = a + [0.25, 0, 0], a + [0.25, 0.25, 0], a + [0, 0.25, 0]
    quads = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
    # the second layer half a square over, so that its leaves are not the first's
    scene = bvh.build_scene(np.concatenate([quads, quads + [0.125, 0.125, 0]]), cfg.fmt, 4,
                            box_fmt=cfg.box_fmt)
    rng = np.random.default_rng([SEED, 17])
    n = 400
    org = np.stack([rng.uniform(0.3, 3.7, n), rng.uniform(0.3, 3.7, n), rng.uniform(-1, 1, n)], 1)
    dirn = np.stack([rng.normal(0, 0.05, n), rng.normal(0, 0.05, n), np.ones(n)], 1)
    rays = make_rays(org, dirn, 0.0, np.inf, CLOSEST, cfg.fmt, cfg.box_fmt)
    r = run_rays(scene, rays, cfg, tmp_path)
    check(r, "coplanar layers, 5/10 RNE boxes")
    assert r.result.hit.mean() > 0.95          # (Moller-Trumbore lets a few through edges)


def bad_rays_case():
    """(scene, rays) of test_bad_rays: 64 good rays, then 64 with NaN or Inf in
    some field, a zero direction, or tmin > tmax."""
    rng = np.random.default_rng([SEED, 13])
    scene = random_scene(SEED + 13, n=300)
    good = random_rays(rng, 64)
    n = 64
    o = rng.uniform(-5, 5, (n, 3))
    d = rng.normal(size=(n, 3))
    tmin = np.zeros(n)
    tmax = np.full(n, np.inf)
    bad = [np.nan, np.inf, -np.inf]
    for i in range(n):
        f = i % 6
        v = bad[i % 3]
        if f == 0:
            o[i, i % 3] = v
        elif f == 1:
            d[i, i % 3] = v
        elif f == 2:
            d[i] = 0.0
        elif f == 3:
            tmin[i] = v
        elif f == 4:
            tmax[i] = np.nan
        else:
            tmin[i], tmax[i] = 5.0, 1.0
    return scene, Rays.concat([good, make_rays(o, d, tmin, tmax, CLOSEST)])


@pytest.mark.parametrize("arch", ARCHS)
def test_bad_rays(arch, tmp_path):
    """NaN and Inf in every field: each such ray takes one pass and misses."""
    scene, rays = bad_rays_case()
    r = run_rays(scene, rays, RtlConfig(arch=arch), tmp_path)
    check(r, "bad rays")
    assert not r.result.hit[64:].any()
    assert (r.model_steps[64:] == 1).all()


@pytest.mark.parametrize("arch", ARCHS)
def test_reset_mid_frame(arch, tmp_path):
    """Reset while rays are in flight, then a clean frame: all answered once, exact."""
    rng = np.random.default_rng([SEED, 14])
    scene = random_scene(SEED + 14)
    rays = random_rays(rng, 800)
    cfg = RtlConfig(arch=arch, dram_jit=20)
    r = run_rays(scene, rays, cfg, tmp_path, reset_at=1500)
    check(r, "after reset")
    assert r.resets == 1
    assert r.cycles > 0


# tni_sys (issue 15): two T&I units of two TRVs sharing a small L2 (two banks of
# 64 sets: it misses often), random stalls inside
SYSTEM = dict(cores=2, n_trv=2, slots=16, l2_sets=64, stall_seed=11, l1t_ooo=1, ist_lanes=2)


def test_system_of_two_cores(tmp_path):
    """Two cores and their shared L2, each taking the next block of rays as it has
    room (policy.CORE_BLOCK):
    a random scene with stalls at the ray sources and the hit sink and DRAM jitter;
    a reset in the middle of a frame, on the LPDDR3 model; NaN/Inf rays.  Every hit
    and step as the model's, every ray once, the cores' summed counters as the
    model's; the L2 both hits and misses."""
    scene, rays, _ = random_case("two", "default")
    cfg = RtlConfig(**SYSTEM, src_stall_pct=30, sink_stall_pct=30, dram_jit=40)
    r = run_rays(scene, rays, cfg, tmp_path / "stalls")
    check(r, "two cores, stalls")
    for k in SHARED_COUNTERS["two"]:
        assert r.counters[k] == r.model.counters[k], k
    assert r.l2["hits"] > 0 and r.l2["misses"] > 0
    assert r.l2["misses"] == r.dram_bytes // 64         # the L2 alone reads the memory
    # both cores took whole blocks of the send order (one of them the frame's last, short one)
    assert len(r.core_rays) == 2 and min(r.core_rays) > 0
    assert sum(c % policy.CORE_BLOCK for c in r.core_rays) == len(rays) % policy.CORE_BLOCK
    r = run_rays(scene, rays, RtlConfig(**SYSTEM, dram="lpddr3"), tmp_path / "reset", reset_at=1500)
    check(r, "two cores, after a reset")
    assert r.resets == 1 and sum(r.dram[k] for k in ("row_hits", "row_misses", "row_empties")) > 0
    scene, rays = bad_rays_case()
    r = run_rays(scene, rays, RtlConfig(**SYSTEM), tmp_path / "bad")
    check(r, "two cores, bad rays")
    assert not r.result.hit[64:].any() and (r.model_steps[64:] == 1).all()


def test_a_core_block_of_no_rays_is_refused():
    """bench/table2.py --core-block 0: one line naming it, a non-zero exit, no run."""
    with pytest.raises(ValueError, match="core block 0"):
        RtlConfig(cores=2, core_block=0).check()
    p = subprocess.run([sys.executable, "bench/table2.py", "--core-block", "0", "--no-area"],
                       cwd=Path(__file__).resolve().parents[2], capture_output=True, text=True, timeout=120)
    assert p.returncode != 0 and p.stderr.strip().splitlines() == ["table2: core block 0: must be at least 1 ray"]


def test_bad_latency_options_are_refused():
    """make sim SIM_ARGS=--ist-lanes 3: one line naming it, exit 2, nothing run."""
    with pytest.raises(ValueError, match="L1T_OOO=2"):
        RtlConfig(l1t_ooo=2).check()
    with pytest.raises(ValueError, match="IST_LANES=8"):
        RtlConfig(ist_lanes=8).check()
    p = subprocess.run([sys.executable, "-m", "tb.tni.main", "--ist-lanes", "3", "--res", "4x2"],
                       cwd=Path(__file__).resolve().parents[2], capture_output=True, text=True, timeout=120)
    assert p.returncode == 2 and p.stderr.strip().splitlines() == [
        "error: IST_LANES=3: must be 1, 2 or 4, and at most L1I_SETS=128 (each lane's L1 takes "
        "L1I_SETS / IST_LANES sets)"]


def test_bad_ray_dealing_is_refused():
    """make sim SIM_ARGS=--ray-spill-div 200: one line naming it, exit 2, nothing run."""
    with pytest.raises(ValueError, match="RAY_BLOCK=-1"):
        RtlConfig(ray_block=-1).check()
    p = subprocess.run([sys.executable, "-m", "tb.tni.main", "--ray-spill-div", "200", "--res", "4x2"],
                       cwd=Path(__file__).resolve().parents[2], capture_output=True, text=True, timeout=120)
    assert p.returncode == 2 and p.stderr.strip().splitlines() == [
        "error: RAY_SPILL_DIV=200: must be 0 (no ray leaves its home TRV) .. SLOTS=128 (a TRV with "
        "SLOTS / RAY_SPILL_DIV free slots takes one)"]


def test_a_walk_on_no_fronts_is_refused():
    """make sim SIM_ARGS=--fronts 0: one line naming it, exit 2, nothing run."""
    with pytest.raises(ValueError, match="fronts 0"):
        RtlConfig(fronts=0).check()
    p = subprocess.run([sys.executable, "-m", "tb.tni.main", "--fronts", "0", "--res", "4x2"],
                       cwd=Path(__file__).resolve().parents[2], capture_output=True, text=True, timeout=120)
    assert p.returncode == 2 and p.stderr.strip().splitlines() == ["error: fronts 0: must be 1 .. 65536"]


def test_bus_table_reordered(tmp_path):
    """Fields of the token, job and job-ray buses swapped in model/buses.py: the
    RTL built on the headers generated from that table still matches the model
    hit for hit and step for step (nothing in rtl/ assumes a field order)."""
    from model import buses as B
    table = B.BUSES
    for bus, a, b in ((B.TOKEN, "node", "cur"), (B.JOB, "ray", "list"),
                      (B.JLIST, "first", "count"), (B.JRAY, "org", "tmax")):
        table = B.reordered(bus, a, b, table)
    inc = tmp_path / "include"
    B.write_verilog_headers(inc, table)
    assert sorted(B.stale_headers(inc)) == ["tni_bus.vh", "tni_bus_tok.vh"]
    cfg = RtlConfig(n_trv=2, slots=16, stack_depth=2, include=str(inc))
    rng = np.random.default_rng([SEED, 16])
    r = run_rays(random_scene(SEED + 16, n=400), random_rays(rng, 200), cfg, tmp_path)
    check(r, "reordered buses")


def test_scoreboard_catches_errors():
    """The comparison itself: a flipped hit bit, a wrong step, a lost and a
    duplicated ray are all reported (no simulator needed)."""
    rng = np.random.default_rng([SEED, 15])
    scene = random_scene(SEED + 15, n=300)
    rays = random_rays(rng, 50)
    from model.fp import FP32, encode
    m = T.traverse("two", scene, rays, stack_depth=4, trace=True)
    n = len(rays)
    hits = np.stack([np.arange(n), m.hit, np.where(m.hit, m.prim, 0xFFFFFFFF),
                     encode(m.t, FP32), encode(m.u, FP32), encode(m.v, FP32)], 1).astype(np.uint64)
    tr = np.stack([m.trace["ray"], m.trace["kind"], m.trace["node"].astype(np.int64) & 0xFFFFFFFF,
                   m.trace["hits"], m.trace["action"],
                   m.trace["next"].astype(np.int64) & 0xFFFFFFFF, m.trace["npop"],
                   np.arange(len(m.trace))], 1).astype(np.uint64)
    assert compare(m, hits, tr, FP32, n)[:2] == (0, 0)
    assert compare(m, hits, tr, FP32, n, block=3)[:2] == (0, 0)      # the streamed path
    h2 = hits.copy()
    h2[3, 3] ^= 1
    assert compare(m, h2, tr, FP32, n)[0] == 1
    t2 = tr.copy()
    t2[5, 4] ^= 2
    hb, tb_, msgs = compare(m, hits, t2, FP32, n)
    assert tb_ == 1 and f"ray {int(tr[5, 0])} step" in msgs[0]
    assert compare(m, hits, t2, FP32, n, block=2) == (hb, tb_, msgs)
    h3 = np.concatenate([hits[1:], hits[2:3]])      # ray 0 lost, ray 2 twice
    hb, _, msgs = compare(m, h3, tr, FP32, n)
    assert hb == 2 and "exactly once" in msgs[0]
    assert compare(m, hits, tr[:-1], FP32, n)[1] == 1   # a missing last step


def test_tile_order_is_a_permutation():
    o = tile_order(37, 21, 8)
    assert np.array_equal(np.sort(o), np.arange(37 * 21))
    assert list(o[:3]) == [0, 1, 2] and o[8] == 37     # scanline inside the first tile


def test_tile_order_on_fronts():
    """F fronts: the one-front walk cut into F spans of tiles, a tile of each in turn."""
    one = tile_order(64, 32, 8)                 # 8 x 4 whole tiles of 64 rays
    four = tile_order(64, 32, 8, fronts=4)
    assert np.array_equal(np.sort(four), np.arange(64 * 32))
    tiles = one.reshape(-1, 64)                  # the one-front walk's tiles, in order
    assert np.array_equal(four.reshape(-1, 64), tiles.reshape(4, 8, 64).transpose(1, 0, 2).reshape(-1, 64))
    assert np.array_equal(tile_order(37, 21, 8, fronts=1), tile_order(37, 21, 8))
    for f in (2, 3, 5, 24):                      # partial tiles, uneven spans, a front a tile
        o = tile_order(37, 21, 8, fronts=f)
        assert np.array_equal(np.sort(o), np.arange(37 * 21))
    with pytest.raises(ValueError, match="fronts=0"):
        tile_order(8, 8, 8, fronts=0)


def test_shadow_order_follows_the_hits():
    """Shadow rays go out hit by hit in the primary rays' order, one per light."""
    pix = tile_order(16, 8, 8)
    hit = np.zeros(16 * 8, bool)
    hit[[3, 10, 17]] = True                 # pixels 3 and 17 in the first tile, 10 in the second
    o = shadow_order(pix, hit, 2)          # render lists [light 0: 3 10 17, light 1: 3 10 17]
    assert o.tolist() == [0, 3, 2, 5, 1, 4]


@pytest.mark.parametrize("arch", ARCHS)
@pytest.mark.parametrize("name", sorted(SHARED_MESHES))
def test_shared_mesh(name, arch, tmp_path):
    """Every third-party mesh, primary and shadow rays at 32x24, through the RTL."""
    if not SHARED.is_dir():
        pytest.skip(f"shared scenes folder {SHARED} is absent")
    p = tmp_path / f"{name}.toml"
    p.write_text(shared_scene_text(name, 32, 24, 1, SHARED))
    spec = load_scene(p)
    cfg = RtlConfig(arch=arch)
    scene = bvh.build_scene(spec.tris, cfg.fmt, spec.bvh)
    img = bvh.memory_image(scene)
    runs = []

    def tracer(rays, kind):
        r = run_rays(scene, rays, cfg, tmp_path / kind, image=img, label=kind)
        runs.append((kind, r))
        return r.result

    render.render(spec, cfg.fmt, tracer)
    for kind, r in runs:
        check(r, f"{name} {arch} {kind}")
    assert runs[0][1].result.hit.sum() > 0.05 * 32 * 24, "camera sees almost nothing"


def test_make_sim_cli(tmp_path):
    """`make sim`'s entry point on the default scene: image, report, 0 mismatches;
    bad input: one error line and exit status 2."""
    out = tmp_path / "sim"
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    p = subprocess.run([sys.executable, "-m", "tb.tni.main", "--res", "24x16", "--out", str(out)],
                       cwd=ROOT, env=env, capture_output=True, text=True, timeout=1800)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    rep = json.loads((out / "report.json").read_text())
    assert rep["mismatches"] == 0 and rep["backend"] == "rtl-verilator"
    assert set(rep["rays"]) == {"primary", "shadow", "reflection"}
    assert rep["rays_simulated"] == rep["rays_total"]
    assert rep["trace_checked"]
    assert (out / "image.png").stat().st_size > 100
    # the baseline through the same entry point: the same rays, the same hits
    out1 = tmp_path / "sim-single"
    p = subprocess.run([sys.executable, "-m", "tb.tni.main", "--res", "24x16", "--arch", "single",
                        "--out", str(out1)], cwd=ROOT, env=env, capture_output=True, text=True,
                       timeout=1800)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    rep1 = json.loads((out1 / "report.json").read_text())
    assert rep1["mismatches"] == 0 and rep1["arch"] == "single"
    assert rep1["counters"]["post_passes"] > 0
    assert rep1["rays"] == rep["rays"] and rep1["primary_hit_rate"] == rep["primary_hit_rate"]
    for bad, what in ((["--res", "0x5"], "RES"), (["--n-trv", "0"], "N_TRV"),
                      (["--arch", "three"], "ARCH"),
                      (["--scene", str(tmp_path / "nope.toml")], "nope.toml")):
        p = subprocess.run([sys.executable, "-m", "tb.tni.main", *bad, "--out", str(tmp_path / "x")],
                           cwd=ROOT, env=env, capture_output=True, text=True, timeout=600)
        assert p.returncode == 2, (bad, p.stderr)
        lines = [ln for ln in p.stderr.splitlines() if ln.strip()]
        assert len(lines) == 1 and what in lines[0], p.stderr


def test_read_hits_needs_a_start_and_whole_records(tmp_path):
    f = tmp_path / "h.bin"
    np.zeros(8, dtype="<u4").tofile(f)
    with pytest.raises(ValueError, match="start"):
        read_hits(f)
    np.zeros(9, dtype="<u4").tofile(f)
    with pytest.raises(ValueError, match="whole number"):
        read_hits(f)
