# SPDX-License-Identifier: MIT
"""Vector generation and model expectations for the ray-box and IST units.

Random vectors plus the directed hard cases of ROBUSTNESS.md; every vector is a
dict of unit input fields (ints) and the model's expected outputs."""
from __future__ import annotations

import numpy as np

from model import fp, geometry as G
from model.fp import Format
from model.rays import make_rays


def pack3(v: np.ndarray, fmt: Format) -> list[int]:
    """(n, 3) format values -> ints x | y << W | z << 2W."""
    b = fp.encode(v, fmt).astype(object)
    w = fmt.width
    return [int(x) | (int(y) << w) | (int(z) << (2 * w)) for x, y, z in b]


def enc(v: np.ndarray, fmt: Format) -> list[int]:
    return [int(x) for x in fp.encode(v, fmt)]


# ------------------------------------------------------------------ ray-box

def box_directed(fmt: Format):
    """(org, dir, tmin, tmax, bmin, bmax, right_hit, case) for ROBUSTNESS B1-B11."""
    inf, nan = np.inf, np.nan
    U = ([0, 0, 0], [1, 1, 1])
    cases = [
        ([0.5, 0.5, -1], [0, 0, 1], 0, inf, *U, True, "B1 +0 inside slab"),
        ([0.5, 0.5, -1], [-0.0, 0, 1], 0, inf, *U, True, "B1/B3 -0 inside slab"),
        ([0.5, 2.0, -1], [0, 0, 1], 0, inf, *U, False, "B1 0 outside slab"),
        ([0.0, 0.5, -1], [0, 0, 1], 0, inf, *U, True, "B2 on min face, d=0"),
        ([1.0, 0.5, -1], [0, 0, 1], 0, inf, *U, True, "B2 on max face, d=0"),
        ([1.0, 1.0, -1], [-0.0, -0.0, 1], 0, inf, *U, True, "B2/B3 on edge, d=-0"),
        ([-1, 0, 0.5], [1, 1, 0], 0, inf, *U, True, "B4 touches an edge"),
        ([-1, -1, -1], [1, 1, 1], 0, inf, *U, True, "B4 through corners"),
        ([0.5, 0.5, -1], [0, 0, 1], 0, inf, [0, 0, 0.5], [1, 1, 0.5], True, "B5 flat box"),
        ([-1, 0.5, 0.5], [1, 0, 0], 0, inf, [0, 0, 0.5], [1, 1, 0.5], True, "B5 in-plane flat box"),
        ([0.5, 0.5, 0.5], [0.3, 0.2, 1], 0.25, inf, *U, True, "B7 origin inside"),
        ([0.5, 0.5, 3.0], [0, 0, 1], 0, inf, *U, False, "B7 box behind"),
        ([0.5, 0.5, -1], [0, 0, 1], 0, 1.0, *U, True, "B8 box entry at tmax"),
        ([0.5, 0.5, -1], [0, 0, 1], 2.0, inf, *U, True, "B8 box exit at tmin"),
        ([0.5, 0.5, -1], [0, 0, 1], 2.5, inf, *U, False, "B8 box before tmin"),
        ([0.5, 0.5, -1], [0, 0, 1], 0, 0.5, *U, False, "B8 box after tmax"),
        ([nan, 0.5, -1], [0, 0, 1], 0, inf, *U, None, "B9 NaN origin"),
        # B9 (invalid rays) is the TRV's ray-valid check; the box unit just stays bit-exact
        ([0.5, 0.5, -1], [0, 0, 1], nan, nan, *U, None, "B9 NaN tmin/tmax"),
        ([0.5, 0.5, -1], [1e-40, 0, 1], 0, inf, *U, True, "B10 subnormal direction"),
        ([0.5, 0.5, -1], [0, 0, 1], 0, inf, [inf] * 3, [-inf] * 3, False, "B11 empty box"),
        ([5, 5, 5], [-1, -1, -1], 0, inf, [inf] * 3, [-inf] * 3, False, "B11 empty box"),
    ]
    return cases


def box_random(fmt: Format, n: int, rng):
    scale = np.exp2(rng.integers(-6, 8, (n, 1)))
    c = rng.uniform(-10, 10, (n, 3)) * scale
    e = np.exp2(rng.uniform(-8, 2, (n, 3))) * scale
    e[rng.random((n, 3)) < 0.05] = 0.0          # flat boxes
    lo, hi = c - e, c + e
    target = c + rng.uniform(-1.6, 1.6, (n, 3)) * e
    o = c + rng.normal(0, 1, (n, 3)) * 20 * scale
    inside = rng.random(n) < 0.05
    o[inside] = c[inside]
    d = target - o
    d[rng.random((n, 3)) < 0.08] = 0.0
    d[rng.random((n, 3)) < 0.03] *= -0.0
    on_face = rng.random(n) < 0.05
    ax = rng.integers(0, 3, n)
    o[on_face, ax[on_face]] = lo[on_face, ax[on_face]]
    d[on_face, ax[on_face]] = 0.0
    tmin = np.where(rng.random(n) < 0.8, 0.0, rng.uniform(0, 2, n))
    tmax = np.where(rng.random(n) < 0.7, np.inf, rng.uniform(0.5, 3, n))
    bad = rng.random(n) < 0.01
    o[bad, 0] = np.nan
    tmax[rng.random(n) < 0.005] = np.nan
    return o, d, tmin, tmax, lo, hi


def box_expect(fmt, o, d, tmin, tmax, lo, hi, num):
    """Rays and boxes in fmt and the model's answers.  Every third ray's max planes
    subtract an origin one ulp below its min planes' (a box format narrower than
    the ray's rounds the origin both ways, make_rays), so the two origin ports
    differ."""
    r = make_rays(o, d, tmin, tmax, 0, fmt)
    apart = np.arange(len(r)) % 3 == 0
    r.borg_max = np.where(apart[:, None], fp.step_ulps(r.org, -1, fmt), r.org)
    lo = fp.quantize(lo, fmt, fp.RDN)
    hi = fp.quantize(hi, fmt, fp.RUP)
    hit, entry = G.ray_box(r.borg_min, r.inv, r.tmin, r.tmax, lo, hi, num, r.borg_max)
    return r, lo, hi, hit, entry


# ------------------------------------------------------------------ triangles

def tri_random(fmt: Format, n: int, rng):
    scale = np.exp2(rng.integers(-8, 10, (n, 1, 1)))
    off = rng.uniform(-1, 1, (n, 1, 3)) * np.exp2(rng.integers(-4, 12, (n, 1, 1)))
    tri = rng.uniform(-1, 1, (n, 3, 3)) * scale + off
    k = rng.random(n)
    tri[k < 0.03, 2] = tri[k < 0.03, 1]                                   # repeated vertex
    col = (k >= 0.03) & (k < 0.06)
    tri[col, 2] = 2 * tri[col, 1] - tri[col, 0]                          # collinear
    w = rng.dirichlet([1, 1, 1], n) * rng.uniform(0.7, 1.3, (n, 1))     # in/out
    edge = rng.random(n) < 0.15
    w[edge, rng.integers(0, 3, edge.sum())] = 0
    p = np.einsum("nk,nkd->nd", w, tri)
    o = p + rng.normal(0, 1, (n, 3)) * np.abs(tri).max((1, 2))[:, None] * rng.uniform(0.05, 3, (n, 1))
    d = p - o
    par = rng.random(n) < 0.03                                          # parallel to the plane
    d[par] = (tri[par, 1] - tri[par, 0])
    tmin = np.where(rng.random(n) < 0.8, 0.0, rng.uniform(0, 0.9, n))
    tmax = np.where(rng.random(n) < 0.6, np.inf, rng.uniform(0.8, 1.2, n))
    has = rng.random(n) < 0.3
    anyh = rng.random(n) < 0.3
    o[rng.random(n) < 0.005, 1] = np.nan
    return tri, o, d, tmin, tmax, has, anyh


def tri_expect(fmt, tri, o, d, tmin, tmax, has, anyh, num):
    r = make_rays(o, d, tmin, tmax, 0, fmt)
    tri = fp.quantize(tri, fmt)
    ok, t, u, v = G.ray_tri(r.org, r.dir, r.k, r.shear, tri[:, 0], tri[:, 1], tri[:, 2], num)
    acc = G.accept(ok, t, r.tmin, r.tmax, has, anyh)
    return r, tri, ok, acc, t, u, v
