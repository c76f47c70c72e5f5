# SPDX-License-Identifier: MIT
"""The numerical hard cases of ../shared/ROBUSTNESS.md on the golden model.

The same vectors go through the RTL units once they exist (issue 3)."""
from __future__ import annotations

import numpy as np
import pytest

from model import bvh, fp, geometry as G
from model.fp import FP32, Format
from model.rays import ANY, CLOSEST, make_rays
from model.traverse import traverse

from tb.geom.vectors import edge_aimed_case

from .conftest import SEED

NUM = G.Numerics()
BOX_LO = np.array([[0.0, 0.0, 0.0]])
BOX_HI = np.array([[1.0, 1.0, 1.0]])


def box_hit(o, d, lo=BOX_LO, hi=BOX_HI, tmin=0.0, tmax=np.inf, num=NUM):
    r = make_rays(np.array(o, float), np.array(d, float), tmin, tmax, CLOSEST, num.fmt)
    h, e = G.ray_box(r.org, r.inv, r.tmin, r.tmax, np.broadcast_to(lo, r.org.shape),
                     np.broadcast_to(hi, r.org.shape), num)
    return h, e


@pytest.mark.parametrize("num", [G.Numerics(), G.Numerics(box_rounding=G.BOX_RNE, box_ulps=0)],
                         ids=["directed", "rne"])
def test_b1_b2_b3_zero_direction_components(num):
    # B1: d_x = +-0 with the origin strictly inside the x slab: decided by the others
    h, e = box_hit([[0.5, 0.5, -1], [0.5, 0.5, -1], [0.5, 2.0, -1], [1.5, 0.5, -1]],
                   [[0, 0, 1], [-0.0, 0, 1], [0, 0, 1], [0, 0, 1]], num=num)
    assert h.tolist() == [True, True, False, False]
    assert abs(e[0] - 1.0) < 1e-6 and e[0] == e[1]
    # B2: origin exactly on a face with d = 0 there: 0 * inf = NaN does not constrain
    h, e = box_hit([[0, 0.5, -1], [1, 0.5, -1], [0, 0, -1], [1, 1, -1]],
                   [[0, 0, 1], [0, 0, 1], [0, 0, 1], [-0.0, -0.0, 1]], num=num)
    assert h.all() and np.all(np.isfinite(e))
    # B3: -0.0 picks the near plane from the sign of inv = -inf
    r = make_rays(np.array([[0.5, 0.5, -1.0]]), np.array([[-0.0, 0.0, 1.0]]))
    assert r.inv[0, 0] == -np.inf and r.inv[0, 1] == np.inf


def test_b4_b5_edges_corners_flat_boxes():
    # B4: ray touching only an edge (entry == exit) hits
    h, _ = box_hit([[-1, 0, 0.5]], [[1, 1, 0]])
    assert h.all()
    # B5: flat box (zero extent in z), crossed and in-plane
    lo, hi = np.array([[0, 0, 0.5]]), np.array([[1, 1, 0.5]])
    h, e = box_hit([[0.5, 0.5, -1], [-1, 0.5, 0.5]], [[0, 0, 1], [1, 0, 0]], lo, hi)
    assert h.all()


def test_b7_inside_and_behind():
    h, e = box_hit([[0.5, 0.5, 0.5], [0.5, 0.5, 3]], [[0.3, 0.2, 1], [0, 0, 1]], tmin=0.25)
    assert h.tolist() == [True, False]
    assert e[0] <= 0.25  # clamped to tmin (minus the conservative margin)


def test_b8_hit_at_tmin_and_tmax_boundary():
    # triangle at z = 1; ray from z = 0 along +z: t = 1 exactly
    tris = np.array([[[-1, -1, 1], [3, -1, 1], [-1, 3, 1]]], float)
    s = bvh.build_scene(tris)
    for tmin, tmax, want in [(1.0, 2.0, True), (0.0, 1.0, True), (1.0, 1.0, True),
                             (np.nextafter(np.float32(1), np.float32(2)), 2.0, False),
                             (0.0, np.nextafter(np.float32(1), np.float32(0)), False)]:
        r = make_rays([[0.2, 0.2, 0.0]], [[0, 0, 1]], float(tmin), float(tmax))
        for arch in ("two", "single"):
            assert traverse(arch, s, r).hit[0] == want, (tmin, tmax, arch)


def test_b9_nan_inf_rays_answered_and_b10_subnormals_flushed():
    tiny = 1e-40  # subnormal in binary32
    q = fp.quantize(np.array([tiny, -tiny, 2.0 ** -126]))
    assert q[0] == 0 and q[1] == 0 and np.signbit(q[1]) and q[2] == 2.0 ** -126
    r = make_rays([[0.5, 0.5, -1]], [[tiny, 0, 1]])
    assert r.dir[0, 0] == 0 and r.inv[0, 0] == np.inf  # flushed, then 1/+0


def test_b11_reduced_precision_boxes_contain_geometry_and_empty_box_never_hits():
    rng = np.random.default_rng(SEED)
    tris = rng.uniform(-2, 2, (300, 3, 3))
    s = bvh.build_scene(tris, Format(5, 10), 1)
    leaf = np.nonzero(s.classic.count > 0)[0]
    pid = s.classic.child[leaf]
    assert np.all(s.tris[pid].min(1) >= s.classic.bmin[leaf])
    h, _ = box_hit(rng.uniform(-3, 3, (500, 3)), rng.normal(size=(500, 3)),
                   np.full((1, 3), np.inf), np.full((1, 3), -np.inf))
    assert not h.any()


@pytest.mark.parametrize("tri_test", [G.WATERTIGHT, G.MT])
def test_t10_b6_box_test_conservative_for_the_triangle_test(tri_test):
    """A triangle the IST hits is never culled by its own box (watertight test);
    Moller-Trumbore reports hits slightly outside the exact triangle, which a tight
    box may cull: measured and bounded."""
    n = 200000
    tri, r = edge_aimed_case(n, SEED)
    num = G.Numerics(FP32, G.BOX_DIRECTED, tri_test)
    ok, t, _, _ = G.ray_tri(r.org, r.dir, r.k, r.shear, tri[:, 0], tri[:, 1], tri[:, 2], num)
    hit = ok & (t >= 0)
    bh, _ = G.ray_box(r.org, r.inv, r.tmin, r.tmax, tri.min(1), tri.max(1), num)
    culled = int(np.sum(hit & ~bh))
    rne = G.Numerics(FP32, G.BOX_RNE, tri_test, box_ulps=0)
    bh0, _ = G.ray_box(r.org, r.inv, r.tmin, r.tmax, tri.min(1), tri.max(1), rne)
    culled_rne = int(np.sum(hit & ~bh0))
    print(f"\n{tri_test}: {hit.sum()} edge/vertex hits; culled by box: directed+2ulp {culled}, "
          f"RNE {culled_rne}")
    assert culled_rne > culled  # the hard case is real: the plain RNE test does cull
    if tri_test == G.WATERTIGHT:
        assert culled == 0
    else:
        assert culled <= 0.005 * hit.sum()


def closed_shared_edge_mesh(n=64):
    """A closed, watertight triangulated sphere (octahedron subdivided)."""
    from model.procedural import sphere
    return sphere((0.0, 0.0, 0.0), 1.0, n, n // 2)


@pytest.mark.parametrize("offset", [0.0, 1e5])
def test_t1_t2_t8_closed_mesh_from_inside_never_escapes_watertight(offset):
    rng = np.random.default_rng(SEED)
    tris = closed_shared_edge_mesh() * (1000.0 if offset else 1.0) + offset
    s = bvh.build_scene(tris)
    n = 20000
    o = np.full((n, 3), offset) + rng.normal(0, 0.05 * (1000 if offset else 1), (n, 3))
    d = rng.normal(size=(n, 3))
    # aim a third of the rays exactly at vertices (fans) and edges of the mesh
    v = s.tris[rng.integers(0, len(s.tris), n // 3), rng.integers(0, 3, n // 3)]
    d[: n // 3] = v - o[: n // 3]
    r = make_rays(o, d)
    wt = traverse("two", s, r, G.Numerics(tri_test=G.WATERTIGHT))
    mt = traverse("two", s, r, G.Numerics(tri_test=G.MT))
    print(f"\noffset {offset:g}: escapes watertight {np.sum(~wt.hit)}, Moller-Trumbore {np.sum(~mt.hit)} of {n}")
    assert wt.hit.all()


def test_t3_any_hit_terminates_once_on_shared_edge():
    tris = np.array([[[0, 0, 1], [1, 0, 1], [0, 1, 1]], [[1, 0, 1], [1, 1, 1], [0, 1, 1]]], float)
    s = bvh.build_scene(tris)
    r = make_rays([[0.5, 0.5, 0]], [[0, 0, 1]], 0.0, np.inf, ANY)
    res = traverse("two", s, r, G.Numerics(tri_test=G.WATERTIGHT), trace=True)
    assert res.hit[0] and res.counters["ist_jobs"] == 1
    r = make_rays([[0.5, 0.5, 0]], [[0, 0, 1]])
    a = traverse("two", s, r, G.Numerics(tri_test=G.WATERTIGHT))
    b = traverse("single", s, r, G.Numerics(tri_test=G.WATERTIGHT))
    assert a.hit[0] and a.t[0] == b.t[0] == 1.0


@pytest.mark.parametrize("tri_test", [G.MT, G.WATERTIGHT])
def test_t5_t6_degenerate_and_parallel_never_hit_no_nan(tri_test):
    num = G.Numerics(tri_test=tri_test)
    v = np.array([
        [[0, 0, 1], [1, 1, 1], [2, 2, 1]],      # collinear
        [[0, 0, 1], [0, 0, 1], [1, 0, 1]],      # repeated vertex
        [[0, 0, 1], [0, 0, 1], [0, 0, 1]],      # a point
        [[-1, -1, 1], [1, -1, 1], [0, 1, 1]],   # fine, but the ray is parallel to it
        [[-1, 0, -1], [1, 0, -1], [0, 0, 1]],   # the ray lies in its plane
    ], float)
    o = np.array([[0.5, 0.5, 0], [0.2, 0, 0], [0, 0, 0], [0, 0, 0.5], [0, 0, -3]], float)
    d = np.array([[0, 0, 1], [0, 0, 1], [0, 0, 1], [1, 0, 0], [0, 0, 1]], float)
    r = make_rays(o, d)
    ok, t, u, vv = G.ray_tri(r.org, r.dir, r.k, r.shear, v[:, 0], v[:, 1], v[:, 2], num)
    assert not ok.any()
    assert not np.any(np.isnan(t[ok]))
    s = bvh.build_scene(v[:3])  # the degenerate ones only: no NaN escapes, no hit
    res = traverse("two", s, r, num)
    assert not res.hit.any() and np.all(np.isinf(res.t))


@pytest.mark.parametrize("scale", [1e-8, 1e-3, 1.0, 1e3, 1e8])
def test_t7_slivers_at_all_scales(scale):
    rng = np.random.default_rng(SEED)
    n = 5000
    base = rng.uniform(-1, 1, (n, 1, 3))
    a = rng.normal(size=(n, 3))
    b = a + rng.normal(0, 1e-3, (n, 3))   # needle: two edges nearly parallel
    tris = np.stack([base[:, 0], base[:, 0] + a, base[:, 0] + b], axis=1) * scale
    tris = fp.quantize(tris)
    w = rng.dirichlet([2, 2, 2], n)
    p = np.einsum("nk,nkd->nd", w, tris)
    nrm = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
    nrm /= np.linalg.norm(nrm, axis=1, keepdims=True)
    o = p + nrm * scale
    r = make_rays(o, p - o)
    for tri_test in (G.MT, G.WATERTIGHT):
        ok, t, u, v = G.ray_tri(r.org, r.dir, r.k, r.shear, tris[:, 0], tris[:, 1], tris[:, 2],
                                G.Numerics(tri_test=tri_test))
        assert ok.mean() > 0.99, (tri_test, ok.mean())
        # t within a stated bound: the exact t is 1 for interior points
        err = np.abs(t[ok] - 1.0)
        assert np.percentile(err, 99) < 1e-3, (tri_test, np.percentile(err, 99))


def test_t9_shadow_rays_leave_their_own_surface():
    from model import render
    from model.scene import load_scene
    from .conftest import ROOT
    spec = load_scene(ROOT / "scenes" / "default.toml", 64, 64)
    s = bvh.build_scene(spec.tris)
    got = {}

    def tracer(rays, kind):
        got[kind] = traverse("two", s, rays)
        return got[kind]

    render.render(spec, FP32, tracer)
    sh, pr = got["shadow"], got["primary"]
    own = np.tile(pr.prim[pr.hit], len(spec.lights))
    # the tmin offset keeps every shadow ray off the triangle it starts on
    assert sh.hit.mean() < 0.5
    assert not np.any(sh.hit & (sh.prim == own))
