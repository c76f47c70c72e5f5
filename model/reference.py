# SPDX-License-Identifier: MIT
"""The FP64 reference: the truth every precision configuration is measured against.

The same rays, traced in float64 on the unrounded scene (the vertices as the
mesh or the procedural scene gives them, never rounded into a format), with a
watertight triangle test whose ties are decided exactly:

* **Triangle test**: Woop, Benthin and Wald (JCGT 2013) in float64: the vertices
  relative to the origin, permuted by the ray's axes (geometry.watertight_axes),
  sheared by S = (dx/dz, dy/dz, 1/dz) in float64; the edge functions U, V, W of the
  sheared vertices.  An edge function that rounds to 0 is recomputed exactly, in
  rational arithmetic from the float64 sheared coordinates (Woop's double-precision
  fallback, taken to exact), so a ray through an edge or a vertex shared by two
  triangles finds at least one of them: no ray leaks through a closed mesh.
* **Inside**: U, V, W all >= 0 or all <= 0 (edges and vertices count), and
  det = U + V + W != 0 (a ray in the triangle's plane misses).
* **Distance**: t = (U az + V bz + W cz) / det in float64; a candidate counts when
  tmin <= t <= tmax.
* **Closest hit**: the smallest t; among equal t, the smallest original
  primitive id.  Every ray is traced for its closest hit, any-hit (shadow) rays
  too: their truth is whether there is a hit at all.
* **Culling**: a binary SAH BVH of the float64 triangles (bvh.build_classic, its
  boxes exact min/max of the vertices) with a conservative slab test (the far
  distance scaled by 1 + 2 gamma_3, Ize, JCGT 2013): a box is never culled when
  the exact ray meets it, so the BVH changes no answer, only the work.

The reference is float64, not exact: t carries float64's rounding (relative
error a few times 2**-53, 10**-15), which is below any format the unit runs
(FP32's unit roundoff is 6 * 10**-8) by seven orders of magnitude.
"""
from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from .bvh import _segments, build_classic
from .geometry import watertight_axes

U64 = 2.0 ** -53


def gamma(n: int) -> float:
    """Higham's gamma_n = n u / (1 - n u) for float64."""
    return n * U64 / (1 - n * U64)


FAR_SCALE = 1 + 2 * gamma(3)


@dataclass
class Truth:
    hit: np.ndarray    # (n,) bool
    t: np.ndarray      # (n,) float64, inf without a hit
    prim: np.ndarray   # (n,) original primitive id, -1 without a hit


def _exact_edge(ax, ay, bx, by) -> float:
    """ax * by - ay * bx of float64 values, exactly, rounded once to float64 (its
    sign is exact)."""
    return float(Fraction(ax) * Fraction(by) - Fraction(ay) * Fraction(bx))


def watertight64(org, dirn, v0, v1, v2):
    """The reference triangle test for pairs (row i: ray i against triangle i):
    (ok, t).  All arguments (n, 3) float64."""
    k, dx, dy, dz = watertight_axes(dirn)
    with np.errstate(all="ignore"):
        sx, sy, sz = dx / dz, dy / dz, 1.0 / dz

        def prep(v):
            p = np.take_along_axis(v - org, k, -1)
            return p[:, 0] - sx * p[:, 2], p[:, 1] - sy * p[:, 2], sz * p[:, 2]

        ax, ay, az = prep(v0)
        bx, by, bz = prep(v1)
        cx, cy, cz = prep(v2)
        U = cx * by - cy * bx
        V = ax * cy - ay * cx
        W = bx * ay - by * ax
        for E, (px, py, qx, qy) in ((U, (cx, cy, bx, by)), (V, (ax, ay, cx, cy)), (W, (bx, by, ax, ay))):
            for i in np.nonzero((E == 0) & np.isfinite(px * qy) & np.isfinite(py * qx))[0]:
                E[i] = _exact_edge(px[i], py[i], qx[i], qy[i])
        inside = ~(((U < 0) | (V < 0) | (W < 0)) & ((U > 0) | (V > 0) | (W > 0)))
        det = U + V + W
        t = (U * az + V * bz + W * cz) / det
    return inside & (det != 0) & np.isfinite(t), t


def through_vertices_and_edges(tris):
    """Every vertex of ``tris`` (n, 3, 3) and every edge's midpoint, (6n, 3): the
    points a ray aims at to find a leak in a closed mesh (ROBUSTNESS T1, T2)."""
    tris = np.asarray(tris, dtype=np.float64)
    return np.concatenate([tris.reshape(-1, 3), (tris + np.roll(tris, 1, axis=1)).reshape(-1, 3) / 2])


def _slabs(org, inv, tmin, tmax, bmin, bmax):
    """Conservative ray-box test, pairs of rows (float64)."""
    with np.errstate(all="ignore"):
        t0 = (bmin - org) * inv
        t1 = (bmax - org) * inv
    # an axis with d = 0 and the origin on a slab plane gives 0 * inf: inside
    near = np.where(np.isnan(t0) | np.isnan(t1), -np.inf, np.minimum(t0, t1)).max(axis=1)
    far = np.where(np.isnan(t0) | np.isnan(t1), np.inf, np.maximum(t0, t1)).min(axis=1)
    # the far distance moved away from 0 by 2 gamma_3 of itself (outward on either side)
    far = np.where(far > 0, far * FAR_SCALE, far / FAR_SCALE)
    return np.maximum(near, tmin) <= np.minimum(far, tmax)


class Reference:
    """A float64 scene: ``Reference(tris).trace(org, dirn, tmin, tmax)``."""

    def __init__(self, tris, prim_id=None, leaf_size: int = 4):
        tris = np.asarray(tris, dtype=np.float64)
        if tris.ndim != 3 or tris.shape[1:] != (3, 3) or not len(tris):
            raise ValueError(f"reference: triangles of shape (n, 3, 3) expected, got {tris.shape}")
        if not np.all(np.isfinite(tris)):
            raise ValueError("reference: a vertex is not finite")
        self.bvh, order = build_classic(tris, leaf_size)
        self.tris = tris[order]
        pid = np.arange(len(tris)) if prim_id is None else np.asarray(prim_id)
        self.prim_id = pid[order]
        # a ray's stack: a pop pushes at most 2, so depth + 2 is room (the depth is
        # a loop over the nodes, done once per scene)
        self.stack_room = self.bvh.depth() + 2

    def trace(self, org, dirn, tmin=0.0, tmax=np.inf) -> Truth:
        org = np.asarray(org, dtype=np.float64).reshape(-1, 3)
        dirn = np.asarray(dirn, dtype=np.float64).reshape(-1, 3)
        n = len(org)
        tmin = np.broadcast_to(np.asarray(tmin, dtype=np.float64), (n,))
        best_t = np.broadcast_to(np.asarray(tmax, dtype=np.float64), (n,)).copy()
        best_p = np.full(n, -1, dtype=np.int64)   # position in self.tris
        with np.errstate(all="ignore"):
            inv = 1.0 / dirn
        b = self.bvh
        stack = np.zeros((n, self.stack_room), dtype=np.int64)   # every ray's nodes to visit
        sp = np.ones(n, dtype=np.int64)     # node 0 on every stack
        while True:
            live = np.nonzero(sp > 0)[0]
            if not len(live):
                break
            sp[live] -= 1
            node = stack[live, sp[live]]
            ok = _slabs(org[live], inv[live], tmin[live], best_t[live], b.bmin[node], b.bmax[node])
            live, node = live[ok], node[ok]
            leaf = b.count[node] > 0
            # inner: push both children (right = left + 1)
            r, nd = live[~leaf], node[~leaf]
            stack[r, sp[r]] = b.child[nd]
            stack[r, sp[r] + 1] = b.child[nd] + 1
            sp[r] += 2
            # leaves: every (ray, triangle) pair
            r, nd = live[leaf], node[leaf]
            if len(r):
                cnt = b.count[nd]
                tri = _segments(b.child[nd], cnt)
                ray = np.repeat(r, cnt)
                hit, t = watertight64(org[ray], dirn[ray], *(self.tris[tri, j] for j in range(3)))
                hit &= (t >= tmin[ray]) & (t <= best_t[ray])
                ray, tri, t = ray[hit], tri[hit], t[hit]
                if len(ray):
                    # the best candidate per ray: least t, then least primitive id
                    o = np.lexsort((self.prim_id[tri], t, ray))
                    ray, tri, t = ray[o], tri[o], t[o]
                    first = np.ones(len(ray), dtype=bool)
                    first[1:] = ray[1:] != ray[:-1]
                    ray, tri, t = ray[first], tri[first], t[first]
                    old = best_p[ray]
                    better = (old < 0) | (t < best_t[ray]) | \
                        ((t == best_t[ray]) & (self.prim_id[tri] < self.prim_id[np.maximum(old, 0)]))
                    best_t[ray[better]] = t[better]
                    best_p[ray[better]] = tri[better]
        hit = best_p >= 0
        return Truth(hit, np.where(hit, best_t, np.inf), np.where(hit, self.prim_id[np.maximum(best_p, 0)], -1))


def compare(truth: Truth, hit, t, prim, closest=None) -> dict:
    """A configuration's answers against the truth: counts of rays, of false misses
    (the truth hits, the configuration does not) and false hits, and for closest-hit
    rays that both hit: other primitives, and t's relative error (median, 99th
    percentile, max).  ``closest``: (n,) bool, the closest-hit rays (default all)."""
    hit = np.asarray(hit, dtype=bool)
    closest = np.ones(len(hit), dtype=bool) if closest is None else np.asarray(closest, dtype=bool)
    both = truth.hit & hit & closest
    with np.errstate(all="ignore"):
        rel = np.abs(np.asarray(t, dtype=np.float64)[both] - truth.t[both]) / np.abs(truth.t[both])
    rel = rel[np.isfinite(rel)]
    q = (lambda p: float(np.quantile(rel, p))) if len(rel) else (lambda p: 0.0)
    return {"rays": int(len(hit)), "truth_hits": int(truth.hit.sum()), "hits": int(hit.sum()),
            "false_misses": int((truth.hit & ~hit).sum()), "false_hits": int((~truth.hit & hit).sum()),
            "other_prim": int((both & (np.asarray(prim) != truth.prim)).sum()),
            "t_rel_median": q(0.5), "t_rel_p99": q(0.99), "t_rel_max": q(1.0)}
