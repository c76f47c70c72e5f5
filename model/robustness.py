# SPDX-License-Identifier: MIT
"""The numerical hard cases of ROBUSTNESS.md, run at any numerical configuration.

``run(num)`` gives, per case, whether the configuration does what is right for
it ("right") and what was measured.  tests/test_robustness.py asserts which
cases each configuration of model/accuracy.py gets right (and the counts where
it does not); `make accuracy` reports them per configuration.

The vectors are the tests' own (one definition here): boxes and rays of B1-B11,
a closed sphere for T1/T2/T8, triangles over 20 binades aimed at edges and
vertices for T10/B6, slivers from 1e-8 to 1e8 for T7 (the scales a format can
hold), the default scene's shadow rays for T9.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from . import bvh, fp, geometry as G, procedural
from .fp import FP32, Format
from .rays import ANY, CLOSEST, make_rays
from .reference import through_vertices_and_edges
from .traverse import ARCHS, traverse

SEED = 20240612
ALL_ARCHS = tuple(ARCHS)
BOX_LO = np.array([[0.0, 0.0, 0.0]])
BOX_HI = np.array([[1.0, 1.0, 1.0]])


def box_hit(o, d, num: G.Numerics, lo=BOX_LO, hi=BOX_HI, tmin=0.0, tmax=np.inf):
    r = make_rays(np.array(o, float), np.array(d, float), tmin, tmax, CLOSEST, num.fmt, num.box_fmt)
    return G.ray_box(r.borg_min, r.inv, r.btmin, r.btmax, np.broadcast_to(lo, r.org.shape),
                     np.broadcast_to(hi, r.org.shape), num, r.borg_max)


def edge_aimed_case(n, seed, scale_exp=10, offset_exp=14, fmt: Format = FP32,
                    box_fmt: Format | None = None):
    """ROBUSTNESS B6/T10: triangles over 20 binades of scale and offset, rays aimed at
    a point on an edge or a vertex.  Returns (format-rounded triangles, Rays)."""
    rng = np.random.default_rng(seed)
    tri = fp.quantize(rng.uniform(-1, 1, (n, 3, 3)) * np.exp2(rng.integers(-scale_exp, scale_exp, (n, 1, 1)))
                      + rng.uniform(-1, 1, (n, 1, 3)) * np.exp2(rng.integers(-scale_exp, offset_exp, (n, 1, 1))), fmt)
    w = rng.dirichlet([1, 1, 1], n)
    w[np.arange(n), rng.integers(0, 3, n)] = 0
    w /= w.sum(1, keepdims=True)
    vs = rng.random(n) < 0.3
    w[vs] = np.eye(3)[rng.integers(0, 3, vs.sum())]
    p = np.einsum("nk,nkd->nd", w, tri)
    o = p + rng.normal(0, 1, (n, 3)) * np.abs(tri).max((1, 2))[:, None] * rng.uniform(0.01, 3, (n, 1))
    return tri, make_rays(o, p - o, 0.0, np.inf, 0, fmt, box_fmt)


def closed_sphere(offset: float, seed: int = 1):
    """T1/T2/T8's mesh and rays (float64): a closed sphere (48 x 24, vertices in
    FP32 so that its poles close) at ``offset`` on x, rays from random points near
    its centre through every vertex and every edge's midpoint."""
    tris = fp.quantize(procedural.sphere((offset + 0.3, -0.2, 0.1), 2.0, 48, 24), FP32)
    aims = through_vertices_and_edges(tris)
    org = tris.reshape(-1, 3).mean(axis=0) + np.random.default_rng(seed).uniform(-0.5, 0.5, aims.shape)
    return tris, org, aims - org


def model_trace(arch: str, scene: bvh.Scene, rays, num: G.Numerics):
    """The scene cases' default tracer: the golden model's traversal."""
    return traverse(arch, scene, rays, num)


def _fits(x, fmt: Format) -> bool:
    return float(np.max(np.abs(x))) < fmt.max_finite / 4


def b1_b3_zero_direction(num):
    h, e = box_hit([[0.5, 0.5, -1], [0.5, 0.5, -1], [0.5, 2.0, -1], [1.5, 0.5, -1]],
                   [[0, 0, 1], [-0.0, 0, 1], [0, 0, 1], [0, 0, 1]], num)
    b1 = h.tolist() == [True, True, False, False] and e[0] == e[1]
    h2, e2 = box_hit([[0, 0.5, -1], [1, 0.5, -1], [0, 0, -1], [1, 1, -1]],
                     [[0, 0, 1], [0, 0, 1], [0, 0, 1], [-0.0, -0.0, 1]], num)
    r = make_rays(np.array([[0.5, 0.5, -1.0]]), np.array([[-0.0, 0.0, 1.0]]), fmt=num.fmt, box_fmt=num.box_fmt)
    b3 = r.inv[0, 0] == -np.inf and r.inv[0, 1] == np.inf
    return {"right": bool(b1 and h2.all() and np.all(np.isfinite(e2)) and b3)}


def b4_b5_edges_flat_boxes(num):
    h, _ = box_hit([[-1, 0, 0.5]], [[1, 1, 0]], num)
    lo, hi = np.array([[0, 0, 0.5]]), np.array([[1, 1, 0.5]])
    h2, _ = box_hit([[0.5, 0.5, -1], [-1, 0.5, 0.5]], [[0, 0, 1], [1, 0, 0]], num, lo, hi)
    return {"right": bool(h.all() and h2.all())}


def b7_inside_behind(num):
    h, e = box_hit([[0.5, 0.5, 0.5], [0.5, 0.5, 3]], [[0.3, 0.2, 1], [0, 0, 1]], num, tmin=0.25)
    return {"right": bool(h.tolist() == [True, False] and e[0] <= 0.25)}


def b8_tmin_tmax_boundary(num, trace=model_trace, archs=ALL_ARCHS):
    """A hit at t = 1 exactly: inside [1, 2] and [0, 1], outside when the bound is
    the format's next value beyond 1, each architecture."""
    tris = np.array([[[-1, -1, 1], [3, -1, 1], [-1, 3, 1]]], float)
    s = bvh.scene_for(tris, num)
    up, dn = 1.0 + 2.0 ** -num.fmt.man_w, 1.0 - 2.0 ** -(num.fmt.man_w + 1)
    tmin, tmax, want = np.array([(1.0, 2.0, True), (0.0, 1.0, True), (1.0, 1.0, True), (up, 2.0, False),
                                 (0.0, dn, False)]).T
    r = make_rays(np.tile([[0.25, 0.25, 0.0]], (5, 1)), np.tile([[0.0, 0, 1]], (5, 1)), tmin, tmax, CLOSEST,
                  num.fmt, num.box_fmt)
    wrong = sum(int(np.sum(trace(a, s, r, num).hit != want.astype(bool))) for a in archs)
    return {"right": wrong == 0, "wrong": int(wrong)}


def b9_nan_inf_rays(num, trace=model_trace, archs=ALL_ARCHS):
    """NaN and Inf in every field, zero direction, tmin > tmax: answered, no hit."""
    tris = np.array([[[-1, -1, 1], [3, -1, 1], [-1, 3, 1]]], float)
    s = bvh.scene_for(tris, num)
    nan, inf = np.nan, np.inf
    o = np.array([[nan, 0, 0], [0, inf, 0], [0, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, 0]], float)
    d = np.array([[0, 0, 1], [0, 0, 1], [nan, 0, 1], [0, -inf, 1], [0, 0, 0], [0, 0, 1], [0, 0, 1]], float)
    tmin = np.array([0, 0, 0, 0, 0, nan, 2.0])
    tmax = np.array([inf, inf, inf, inf, inf, inf, 1.0])
    bad = 0
    for a in archs:
        res = trace(a, s, make_rays(o, d, tmin, tmax, CLOSEST, num.fmt, num.box_fmt), num)
        bad += int(res.hit.sum()) + int(len(res.hit) != len(o))
    return {"right": bad == 0, "hits": bad}


def b10_subnormals_flushed(num):
    m = num.fmt.min_normal
    q = fp.quantize(np.array([m / 4, -m / 4, m]), num.fmt)
    r = make_rays([[0.5, 0.5, -1]], [[m / 4, 0, 1]], fmt=num.fmt, box_fmt=num.box_fmt)
    return {"right": bool(q[0] == 0 and q[1] == 0 and np.signbit(q[1]) and q[2] == m
                          and r.dir[0, 0] == 0 and r.inv[0, 0] == np.inf)}


def b11_boxes_contain_geometry(num):
    rng = np.random.default_rng(SEED)
    s = bvh.scene_for(rng.uniform(-2, 2, (300, 3, 3)), num, 1)
    leaf = np.nonzero(s.classic.count > 0)[0]
    pid = s.classic.child[leaf]
    inside = bool(np.all(s.tris[pid].min(1) >= s.classic.bmin[leaf])
                  and np.all(s.tris[pid].max(1) <= s.classic.bmax[leaf]))
    h, _ = box_hit(rng.uniform(-3, 3, (500, 3)), rng.normal(size=(500, 3)), num,
                   np.full((1, 3), np.inf), np.full((1, 3), -np.inf))
    return {"right": inside and not h.any()}


def t1_t2_t8_closed_mesh(num, trace=model_trace):
    """Rays from inside a closed sphere through its vertices and edges, at 0, 1e3
    and 1e5 from the origin (those the format can hold, and with quantized nodes
    the box format too: a grid needs finite boxes): leaks."""
    leaks, rays = {}, 0
    for offset in (0.0, 1e3, 1e5):
        tris, org, dirn = closed_sphere(offset)
        if not _fits(tris, num.fmt) or (num.box_quant and not _fits(tris, num.bfmt)):
            continue
        s = bvh.scene_for(tris, num, 4)
        res = trace("two", s, make_rays(org, dirn, 0.0, np.inf, CLOSEST, num.fmt, num.box_fmt), num)
        leaks[f"{offset:g}"] = int((~res.hit).sum())
        rays += len(org)
    return {"right": sum(leaks.values()) == 0, "leaks": leaks, "rays": rays}


def t3_any_hit_shared_edge(num, trace=model_trace, archs=ALL_ARCHS):
    """A ray at the edge two triangles share: an any-hit ray takes one IST job; a
    closest-hit one gets the same t and triangle on each architecture."""
    tris = np.array([[[0, 0, 1], [1, 0, 1], [0, 1, 1]], [[1, 0, 1], [1, 1, 1], [0, 1, 1]]], float)
    s = bvh.scene_for(tris, num)
    r = make_rays([[0.5, 0.5, 0]], [[0, 0, 1]], 0.0, np.inf, ANY, num.fmt, num.box_fmt)
    res = trace("two", s, r, num)
    rc = make_rays([[0.5, 0.5, 0]], [[0, 0, 1]], fmt=num.fmt, box_fmt=num.box_fmt)
    closest = [trace(a, s, rc, num) for a in archs]
    return {"right": bool(res.hit[0] and res.counters["ist_jobs"] == 1 and all(c.hit[0] for c in closest)
                          and all(c.t[0] == 1.0 and c.prim[0] == closest[0].prim[0] for c in closest))}


def t5_t6_degenerate_parallel(num, trace=model_trace):
    """Degenerate triangles, and a ray parallel to a triangle or in its plane: never
    a hit, by the triangle test alone (on the model) and through a scene of the five
    (each moved 10 apart on y, its ray with it)."""
    v = np.array([
        [[0, 0, 1], [1, 1, 1], [2, 2, 1]],      # collinear
        [[0, 0, 1], [0, 0, 1], [1, 0, 1]],      # repeated vertex
        [[0, 0, 1], [0, 0, 1], [0, 0, 1]],      # a point
        [[-1, -1, 1], [1, -1, 1], [0, 1, 1]],   # the ray is parallel to it
        [[-1, 0, -1], [1, 0, -1], [0, 0, 1]],   # the ray lies in its plane
    ], float)
    o = np.array([[0.5, 0.5, 0], [0.2, 0, 0], [0, 0, 0], [0, 0, 0.5], [0, 0, -3]], float)
    d = np.array([[0, 0, 1], [0, 0, 1], [0, 0, 1], [1, 0, 0], [0, 0, 1]], float)
    ok = np.zeros(len(v), bool)
    if trace is model_trace:     # the triangle test alone: the model's arithmetic
        r = make_rays(o, d, fmt=num.fmt, box_fmt=num.box_fmt)
        with np.errstate(all="ignore"):
            ok, _, _, _ = G.ray_tri(r.org, r.dir, r.k, r.shear, v[:, 0], v[:, 1], v[:, 2], num)
    apart = np.array([0.0, 10.0, 0.0]) * np.arange(len(v))[:, None]
    res = trace("two", bvh.scene_for(v + apart[:, None], num),
                make_rays(o + apart, d, fmt=num.fmt, box_fmt=num.box_fmt), num)
    return {"right": bool(not ok.any() and not res.hit.any() and np.all(np.isinf(res.t)))}


def t7_slivers(num, n: int = 5000):
    """Needles at scales 1e-8 .. 1e8 (those the format holds with its normals):
    the least hit fraction over scales and the worst p99 of |t - 1|."""
    rng = np.random.default_rng(SEED)
    base = rng.uniform(-1, 1, (n, 1, 3))
    a = rng.normal(size=(n, 3))
    b = a + rng.normal(0, 1e-3, (n, 3))
    w = rng.dirichlet([2, 2, 2], n)
    frac, err, scales = 1.0, 0.0, []
    for scale in (1e-8, 1e-3, 1.0, 1e3, 1e8):
        if not (scale ** 2 * 1e-6 > num.fmt.min_normal * 1e3 and _fits(10 * scale, num.fmt)):
            continue      # the edges' cross products would flush, or the scale overflow
        tris = fp.quantize(np.stack([base[:, 0], base[:, 0] + a, base[:, 0] + b], axis=1) * scale, num.fmt)
        p = np.einsum("nk,nkd->nd", w, tris)
        nrm = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
        ln = np.linalg.norm(nrm, axis=1, keepdims=True)
        nrm = np.where(ln > 0, nrm / np.where(ln > 0, ln, 1.0), [[0.0, 0.0, 1.0]])   # rounded flat: any side
        o = p + nrm * scale
        r = make_rays(o, p - o, fmt=num.fmt, box_fmt=num.box_fmt)
        with np.errstate(all="ignore"):
            ok, t, _, _ = G.ray_tri(r.org, r.dir, r.k, r.shear, tris[:, 0], tris[:, 1], tris[:, 2], num)
        frac = min(frac, float(ok.mean()))
        if ok.any():
            err = max(err, float(np.percentile(np.abs(t[ok] - 1.0), 99)))
        scales.append(scale)
    bound = max(1e-3, 64 * num.fmt.eps)
    return {"right": frac > 0.99 and err < bound, "least_hit_fraction": round(frac, 5),
            "t_err_p99": err, "t_err_bound": bound, "scales": scales}


def t9_shadow_self_hits(num, trace=model_trace):
    """Shadow rays of the default scene's primary hits that hit the triangle they
    start on (render's tmin offset must keep them off it)."""
    from . import render
    from .scene import load_scene
    spec = load_scene(Path(__file__).resolve().parent.parent / "scenes" / "default.toml", 48, 32)
    s = bvh.scene_for(spec.tris, num, spec.bvh)
    got = {}

    def tracer(rays, kind):
        got[kind] = trace("two", s, rays, num)
        return got[kind]

    render.render(spec, num.fmt, tracer, num.box_fmt)
    sh, pr = got["shadow"], got["primary"]
    own = np.tile(pr.prim[pr.hit], len(spec.lights))
    self_hits = int(np.sum(sh.hit & (sh.prim == own)))
    return {"right": self_hits == 0, "self_hits": self_hits, "rays": len(sh.hit)}


def t10_b6_box_conservative(num, n: int = 40000):
    """Triangles the configuration's triangle test hits at an edge or a vertex,
    culled by their own box under the configuration's box test."""
    tri, r = edge_aimed_case(n, SEED, fmt=num.fmt, box_fmt=num.box_fmt)
    with np.errstate(all="ignore"):
        ok, t, _, _ = G.ray_tri(r.org, r.dir, r.k, r.shear, tri[:, 0], tri[:, 1], tri[:, 2], num)
        hit = ok & (t >= 0)
        # the triangle's own box, rounded outward into the box format as the BVH's are
        lo, hi = fp.quantize(tri.min(1), num.bfmt, fp.RDN), fp.quantize(tri.max(1), num.bfmt, fp.RUP)
        bh, _ = G.ray_box(r.borg_min, r.inv, r.btmin, r.btmax, lo, hi, num, r.borg_max)
    culled = int(np.sum(hit & ~bh))
    return {"right": culled == 0, "culled": culled, "hits": int(hit.sum())}


CASES = {
    "B1-B3": b1_b3_zero_direction, "B4-B5": b4_b5_edges_flat_boxes, "B7": b7_inside_behind,
    "B8": b8_tmin_tmax_boundary, "B9": b9_nan_inf_rays, "B10": b10_subnormals_flushed,
    "B11": b11_boxes_contain_geometry, "T1-T2-T8": t1_t2_t8_closed_mesh, "T3": t3_any_hit_shared_edge,
    "T5-T6": t5_t6_degenerate_parallel, "T7": t7_slivers, "T9": t9_shadow_self_hits,
    "T10-B6": t10_b6_box_conservative,
}


# the cases that trace rays through a scene, which a tracer may run through the RTL
# (tb/tni/sweep.py robust_job); the others test the box and triangle arithmetic alone
SCENE_CASES = ("B8", "B9", "T1-T2-T8", "T3", "T5-T6", "T9")
ARCH_CASES = ("B8", "B9", "T3")      # the scene cases that run each architecture


def run(num: G.Numerics, trace=None, archs=ALL_ARCHS) -> dict:
    """Every case at one configuration: {case: {"right": bool, measures...}}.
    trace(arch, scene, rays, num) -> Result: run the scene cases alone, through it
    (default: every case, on the model); archs: the architectures of ARCH_CASES."""
    out = {}
    for name, fn in CASES.items():
        if trace is None:
            r = fn(num)
        elif name in SCENE_CASES:
            r = fn(num, trace, archs) if name in ARCH_CASES else fn(num, trace)
        else:
            continue
        out[name] = r | {"right": bool(r["right"])}
    return out


def wrong_cases(results: dict) -> list[str]:
    return [k for k, v in results.items() if not v["right"]]
