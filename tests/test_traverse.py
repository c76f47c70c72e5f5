# SPDX-License-Identifier: MIT
"""Two-AABB and single-pipeline traversal: exactness, stack depths, traces, counters."""
from __future__ import annotations

import numpy as np
import pytest

from model import bvh, geometry as G, render
from model.fp import FP32, Format
from model.layout import NULL
from model.rays import ANY, CLOSEST, make_rays
from model.scene import load_scene
from model.traverse import A_IST, A_PUSH, A_SHD, ARCHS, K_BT, K_IST, K_POST, K_TRV, traverse

from .conftest import ROOT, SEED, SHARED_MESHES, shared_scene_file

DEPTHS = [1, 2, 4, 8, 64]


def random_case(seed, n_tris=1500, n_rays=3000, fmt=FP32, leaf_size=4):
    rng = np.random.default_rng(seed)
    c = rng.uniform(-10, 10, (n_tris, 1, 3))
    tris = c + rng.normal(0, 0.8, (n_tris, 3, 3))
    scene = bvh.build_scene(tris, fmt, leaf_size)
    o = rng.uniform(-14, 14, (n_rays, 3))
    d = rng.normal(0, 1, (n_rays, 3))
    d[: n_rays // 10, rng.integers(0, 3)] = 0.0          # axis-parallel components
    d[n_rays // 10: n_rays // 5] *= np.array([0.0, 0.0, 1.0])  # rays along z
    kind = (rng.random(n_rays) < 0.3).astype(np.int8)
    tmax = np.where(rng.random(n_rays) < 0.2, rng.uniform(1, 20, n_rays), np.inf)
    rays = make_rays(o, d, 0.0, tmax, kind, fmt)
    return scene, rays


def brute_force(scene, rays, num):
    """Closest hit t per ray by testing every triangle (oracle for the traversal)."""
    best = np.full(len(rays), np.inf)
    anyhit = np.zeros(len(rays), dtype=bool)
    for lo in range(0, len(scene.tris), 256):
        tri = scene.tris[lo:lo + 256]
        m = len(tri)
        ri = np.repeat(np.arange(len(rays)), m)
        T = np.tile(tri, (len(rays), 1, 1))
        ok, t, _, _ = G.ray_tri(rays.org[ri], rays.dir[ri], rays.k[ri], rays.shear[ri],
                                T[:, 0], T[:, 1], T[:, 2], num)
        good = ok & (t >= rays.tmin[ri]) & (t <= rays.tmax[ri])
        tt = np.where(good, t, np.inf).reshape(len(rays), m)
        best = np.minimum(best, tt.min(axis=1))
        anyhit |= good.reshape(len(rays), m).any(axis=1)
    return best, anyhit


@pytest.mark.parametrize("tri_test", [G.MT, G.WATERTIGHT])
@pytest.mark.parametrize("arch", sorted(ARCHS))
def test_traversal_equals_brute_force(arch, tri_test):
    scene, rays = random_case(SEED, n_tris=600, n_rays=1200)
    num = G.Numerics(FP32, G.BOX_DIRECTED, tri_test)
    res = traverse(arch, scene, rays, num, stack_depth=8)
    best, anyhit = brute_force(scene, rays, num)
    closest = rays.kind == CLOSEST
    assert res.hit.sum() > 100, "too few hits for a meaningful test"
    # closest hit: exactly the brute-force minimum (the box test is conservative)
    assert np.array_equal(res.t[closest], best[closest])
    assert np.array_equal(res.hit[closest], np.isfinite(best[closest]))
    # any hit: hit iff some triangle is hit in range
    assert np.array_equal(res.hit[~closest], anyhit[~closest])


@pytest.mark.parametrize("arch", sorted(ARCHS))
@pytest.mark.parametrize("seed", [SEED, SEED + 1])
def test_stack_depths_bit_identical(arch, seed):
    scene, rays = random_case(seed)
    ref = traverse(arch, scene, rays, stack_depth=64)
    drops = {}
    for depth in DEPTHS:
        r = traverse(arch, scene, rays, stack_depth=depth)
        for f in ("hit", "prim", "t", "u", "v"):
            assert np.array_equal(getattr(r, f), getattr(ref, f)), (depth, f)
        drops[depth] = r.counters["stack_drops"]
    # the short stacks really overflowed and backtracked: the test is not vacuous
    assert drops[1] > 0 and drops[2] > 0
    assert drops[64] == 0


def compare_archs(spec, depth=8):
    scene = bvh.build_scene(spec.tris, FP32, spec.bvh)
    rays, _, _ = render.camera_rays(spec, FP32)
    two = traverse("two", scene, rays, stack_depth=depth, workers=2)
    one = traverse("single", scene, rays, stack_depth=depth, workers=2)
    return rays, two, one


def check_archs_agree(name, two, one):
    assert np.array_equal(two.hit, one.hit), name
    assert np.array_equal(two.t, one.t), name
    diff = np.nonzero(two.prim != one.prim)[0]
    # a different primitive only where two primitives are hit at the same t
    assert len(diff) <= max(5, 0.001 * len(two.prim)), (name, len(diff))
    ratio = (one.counters["trv_passes"] + one.counters["lchd_passes"] + one.counters["rchd_passes"]
             + one.counters["post_passes"]) / two.counters["trv_passes"]
    print(f"\n{name}: TRV passes/ray two-AABB {two.counters['trv_passes'] / len(two.hit):.2f}, "
          f"single {ratio * two.counters['trv_passes'] / len(two.hit):.2f}, ratio {ratio:.2f}; "
          f"primitive differs on {len(diff)} rays (equal t)")
    assert ratio > 1.0
    return diff


@pytest.mark.parametrize("name", ["forest", "car", "default"])
def test_single_matches_two_aabb_procedural(name):
    spec = load_scene(ROOT / "scenes" / f"{name}.toml", 128, 72)
    rays, two, one = compare_archs(spec)
    diff = check_archs_agree(name, two, one)
    _check_equal_t_ties(spec, rays, two, one, diff)


@pytest.mark.parametrize("name", sorted(SHARED_MESHES))
def test_single_matches_two_aabb_shared(name, tmp_path):
    spec = load_scene(shared_scene_file(tmp_path, name, 96, 54))
    rays, two, one = compare_archs(spec)
    diff = check_archs_agree(name, two, one)
    _check_equal_t_ties(spec, rays, two, one, diff)


def _check_equal_t_ties(spec, rays, two, one, diff):
    """Where the primitives differ, both primitives are hit at exactly that t."""
    if not len(diff):
        return
    scene = bvh.build_scene(spec.tris, FP32, spec.bvh)
    pos = np.empty(len(scene.prim_id), dtype=np.int64)
    pos[scene.prim_id] = np.arange(len(scene.prim_id))
    num = G.Numerics()
    for prims in (two.prim[diff], one.prim[diff]):
        tri = scene.tris[pos[prims]]
        ok, t, _, _ = G.ray_tri(rays.org[diff], rays.dir[diff], rays.k[diff], rays.shear[diff],
                                tri[:, 0], tri[:, 1], tri[:, 2], num)
        assert ok.all() and np.array_equal(t, two.t[diff])


def test_trace_is_consistent_with_counters():
    scene, rays = random_case(SEED, n_rays=800)
    r = traverse("two", scene, rays, stack_depth=2, trace=True)
    tr = r.trace
    assert np.count_nonzero((tr["kind"] == K_TRV) | (tr["kind"] == K_BT)) == r.counters["trv_passes"]
    assert np.count_nonzero(tr["kind"] == K_BT) == r.counters["bt_passes"]
    assert np.count_nonzero(tr["kind"] == K_IST) == r.counters["ist_jobs"]
    assert np.count_nonzero(tr["action"] & A_PUSH) == r.counters["pushes"]
    # every ray ends exactly once, on its last step
    last = np.r_[tr["ray"][1:] != tr["ray"][:-1], True]
    assert np.all((tr["action"][last] & A_SHD) != 0)
    # (A_SHD together with A_IST means "done after the IST job": the IST step ends it)
    ends = ((tr["action"] & A_SHD) != 0) & ((tr["action"] & A_IST) == 0)
    assert np.count_nonzero(ends) == len(rays)
    # each step's `next` is the node of the following TRV pass of the same ray
    nxt_trv = (~last) & ((tr["action"] & (A_IST | A_SHD)) == 0)
    follow = np.nonzero(nxt_trv)[0] + 1
    assert np.array_equal(tr["next"][nxt_trv], tr["node"][follow])
    # STACK_DEPTH 2 overflows here, so backtrack passes are in the trace too
    assert r.counters["bt_passes"] > 0


def test_first_step_is_root_two_bvh():
    scene, rays = random_case(SEED, n_rays=50)
    r = traverse("two", scene, rays, trace=True)
    first = np.r_[True, r.trace["ray"][1:] != r.trace["ray"][:-1]]
    assert np.all(r.trace["node"][first] == 0) and np.all(r.trace["kind"][first] == K_TRV)
    assert scene.two.parent[0] == NULL


def test_invalid_rays_are_answered_with_a_miss():
    scene, _ = random_case(SEED, n_rays=10)
    nan, inf = np.nan, np.inf
    o = np.array([[0, 0, -20], [nan, 0, -20], [0, 0, -20], [0, 0, -20], [inf, 0, -20],
                  [0, 0, -20], [0, 0, -20]], dtype=float)
    d = np.array([[0, 0, 1], [0, 0, 1], [0, nan, 1], [0, 0, 0], [0, 0, 1], [0, 0, 1],
                  [0, 0, 1]], dtype=float)
    tmin = np.array([0, 0, 0, 0, 0, 5, nan])
    tmax = np.array([inf, inf, inf, inf, inf, 1, inf])
    for kind in (CLOSEST, ANY):
        rays = make_rays(o, d, tmin, tmax, kind)
        for arch in ARCHS:
            r = traverse(arch, scene, rays, trace=True)
            assert not r.hit[1:].any()
            # bounded time: one pass and done for every invalid ray
            steps = np.bincount(r.trace["ray"], minlength=len(rays))
            assert np.all(steps[1:] == 1)


def test_any_hit_stops_at_first_hit():
    scene, rays = random_case(SEED, n_rays=1000)
    anyr = make_rays(rays.org, rays.dir, 0.0, np.inf, ANY)
    clo = make_rays(rays.org, rays.dir, 0.0, np.inf, CLOSEST)
    a = traverse("two", scene, anyr)
    c = traverse("two", scene, clo)
    assert np.array_equal(a.hit, c.hit)
    assert a.counters["tri_tests"] < c.counters["tri_tests"]
    assert a.counters["trv_passes"] < c.counters["trv_passes"]


@pytest.mark.parametrize("fmt", [Format(8, 15), Format(5, 10)], ids=lambda f: f.name)
def test_other_formats_stack_depths(fmt):
    scene, rays = random_case(SEED, n_tris=800, n_rays=1500, fmt=fmt)
    ref = traverse("two", scene, rays, stack_depth=64)
    for depth in (1, 4):
        r = traverse("two", scene, rays, stack_depth=depth)
        assert np.array_equal(r.t, ref.t) and np.array_equal(r.prim, ref.prim)
    one = traverse("single", scene, rays, stack_depth=4)
    closest = rays.kind == CLOSEST  # any-hit rays keep whichever hit comes first
    assert np.array_equal(one.t[closest], ref.t[closest])
    assert np.array_equal(one.hit, ref.hit)


def test_parallel_equals_serial():
    scene, rays = random_case(SEED, n_rays=5000)
    a = traverse("two", scene, rays, chunk=1024, workers=1, trace=True)
    b = traverse("two", scene, rays, chunk=1024, workers=2, trace=True)
    c = traverse("two", scene, rays, chunk=1 << 20, trace=True)
    for f in ("hit", "prim", "t", "u", "v"):
        assert np.array_equal(getattr(a, f), getattr(b, f))
        assert np.array_equal(getattr(a, f), getattr(c, f))
    assert np.array_equal(a.trace, b.trace) and np.array_equal(a.trace, c.trace)
    assert a.counters == b.counters == c.counters


def test_paper_style_pops_after_the_ist():
    """The paper-style baseline is the lean one but for its leaves: the same hits;
    every IST job of a closest-hit ray is followed by a POST pass of its own at
    the leaf (no child hit, a pop), so its POST passes exceed its LCHD passes by
    its IST jobs (the lean one's are equal); its pops skip by the tmax the job
    left, so it makes no more TRV passes than the lean one."""
    scene, rays = random_case(SEED, n_tris=600, n_rays=1500)
    rays = make_rays(rays.org, rays.dir, rays.tmin, rays.tmax, CLOSEST)
    lean = traverse("single", scene, rays, trace=True)
    paper = traverse("paper", scene, rays, trace=True)
    for f in ("hit", "prim", "t", "u", "v"):
        assert np.array_equal(getattr(paper, f), getattr(lean, f)), f
    c, c1 = paper.counters, lean.counters
    assert c1["post_passes"] == c1["lchd_passes"]
    assert c["post_passes"] - c["lchd_passes"] == c["ist_jobs"] > 0
    assert c["trv_passes"] < c1["trv_passes"]
    # after every IST step (a closest-hit ray goes on after each), its next step is
    # a POST at the leaf
    tr = paper.trace                # in ray order, each ray's steps in order
    i = np.nonzero(tr["kind"] == K_IST)[0]
    assert len(i) == c["ist_jobs"] and not (tr["action"][i] & A_SHD).any()
    assert np.all(tr["ray"][i + 1] == tr["ray"][i]) and np.all(tr["kind"][i + 1] == K_POST)
    assert np.all(tr["node"][i + 1] == tr["next"][i]) and not tr["hits"][i + 1].any()
