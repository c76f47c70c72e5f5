# SPDX-License-Identifier: MIT
"""Ray-box and ray-triangle tests in the emulated format, with a fixed operation order.

The order of operations here is the specification the RTL datapaths implement;
see docs/numerics.md.  All functions are vectorised over rays (or ray/primitive
pairs): every argument is an array with a leading batch axis.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import fp
from .fp import RDN, RNE, RUP, Format

MT = "mt"                # Moller-Trumbore
WATERTIGHT = "wt"        # Woop, Benthin, Wald 2013
BOX_RNE = "rne"          # box test rounded to nearest
BOX_DIRECTED = "directed"  # entry rounded down, exit rounded up (conservative)


@dataclass(frozen=True)
class Numerics:
    """Every numerical choice of one build of the T&I unit.

    ``fmt`` is the triangle format (vertices, the IST, the ray as the IST sees it,
    hits); ``box_fmt`` the box format (node boxes, the ray-AABB test, the TRV's
    stack entries), the same as ``fmt`` when None (FORMAT sets both).  ``box_quant``
    k > 0 quantizes every two-BVH node's child boxes to k-bit steps of a frame of
    its own (model/bvh.py quantize_two: rounded outward, decoded into the box
    format); 0 keeps them as they are."""

    fmt: Format = fp.FP32
    box_rounding: str = BOX_DIRECTED
    tri_test: str = MT
    box_ulps: int = 2   # the box interval grows by this many ulps at each end
    box_fmt: Format | None = None
    box_quant: int = 0

    def __post_init__(self):
        if self.box_quant and not 2 <= self.box_quant <= min(16, self.bfmt.man_w + 1):
            raise ValueError(f"box_quant={self.box_quant}: must be 0 or 2..{min(16, self.bfmt.man_w + 1)} "
                             f"(at most the box format's {self.bfmt.man_w + 1} significand bits)")
        if not 0 <= self.box_ulps <= 255:
            raise ValueError(f"box_ulps={self.box_ulps}: must be in 0..255")
        if self.box_rounding not in (BOX_RNE, BOX_DIRECTED):
            raise ValueError(f"box_rounding={self.box_rounding!r}: expected rne or directed")
        if self.tri_test not in (MT, WATERTIGHT):
            raise ValueError(f"tri_test={self.tri_test!r}: expected mt or wt")

    @property
    def bfmt(self) -> Format:
        """The box format."""
        return self.fmt if self.box_fmt is None else self.box_fmt


def ray_valid(org, dirn, tmin, tmax) -> np.ndarray:
    """Rays the unit traces; any other ray is answered with a miss (ROBUSTNESS B9).

    Valid: finite origin and direction, direction not the zero vector, finite
    tmin, tmax not NaN (+inf allowed), tmin <= tmax.
    """
    ok = np.all(np.isfinite(org), axis=-1) & np.all(np.isfinite(dirn), axis=-1)
    ok &= np.any(dirn != 0, axis=-1)
    ok &= np.isfinite(tmin) & ~np.isnan(tmax) & (tmin <= tmax)
    return ok


def slab_planes(org, inv, bmin, bmax, num: Numerics, org_max=None):
    """Per-axis entry and exit distances (..., 3) of boxes [bmin, bmax].

    The min planes subtract ``org`` and the max planes ``org_max`` (``org`` when
    None): a ray whose box-format origin is rounded up for the one and down for
    the other (make_rays), so that every distance errs outward.

    Near/far planes are picked by the sign bit of inv (so -0 -> -inf picks the
    max plane, B3).  With t = (b - o) * inv written as (o - b) * |inv| when inv is
    negative, entry distances round down and exit distances round up under
    directed rounding with one fixed mode per unit.
    """
    fmt = num.bfmt
    neg = np.signbit(inv)
    ainv = np.abs(inv)
    sgn = np.where(neg, -1.0, 1.0)
    omax = org if org_max is None else org_max
    so_near = sgn * np.where(neg, omax, org)   # exact: a sign flip
    so_far = sgn * np.where(neg, org, omax)
    near_b = sgn * np.where(neg, bmax, bmin)
    far_b = sgn * np.where(neg, bmin, bmax)
    if num.box_rounding == BOX_DIRECTED:
        m_near, m_far = RDN, RUP
    else:
        m_near = m_far = RNE
    a_near = fp.sub(near_b, so_near, fmt, m_near)
    a_far = fp.sub(far_b, so_far, fmt, m_far)
    t_near = fp.mul(a_near, ainv, fmt, m_near)
    t_far = fp.mul(a_far, ainv, fmt, m_far)
    return t_near, t_far


def ray_box(org, inv, tmin, tmax, bmin, bmax, num: Numerics, org_max=None):
    """Slab test.  Returns (hit, entry).  A NaN plane (0 * inf) does not constrain.

    Entry and exit then move box_ulps ulps outward: directed rounding makes the box
    test conservative for the ray (o, 1/inv); the margin covers the difference
    between 1/inv and d that the triangle test sees (ROBUSTNESS B6, T10).
    """
    tn, tf = slab_planes(org, inv, bmin, bmax, num, org_max)
    entry = fp.max_num(fp.max_num(tn[..., 0], tn[..., 1]), fp.max_num(tn[..., 2], tmin))
    exit_ = fp.min_num(fp.min_num(tf[..., 0], tf[..., 1]), fp.min_num(tf[..., 2], tmax))
    if num.box_ulps:
        entry = fp.step_ulps(entry, -num.box_ulps, num.bfmt)
        exit_ = fp.step_ulps(exit_, num.box_ulps, num.bfmt)
    return entry <= exit_, entry


def _dot(a, b, fmt):
    m = fp.mul
    return fp.add(fp.add(m(a[..., 0], b[..., 0], fmt), m(a[..., 1], b[..., 1], fmt), fmt),
                  m(a[..., 2], b[..., 2], fmt), fmt)


def _cross(a, b, fmt):
    m = fp.mul
    s = fp.sub
    x = s(m(a[..., 1], b[..., 2], fmt), m(a[..., 2], b[..., 1], fmt), fmt)
    y = s(m(a[..., 2], b[..., 0], fmt), m(a[..., 0], b[..., 2], fmt), fmt)
    z = s(m(a[..., 0], b[..., 1], fmt), m(a[..., 1], b[..., 0], fmt), fmt)
    return np.stack([x, y, z], axis=-1)


def tri_mt(org, dirn, v0, v1, v2, fmt: Format):
    """Moller-Trumbore.  Returns (ok, t, u, v); ok excludes det == 0 and outside hits."""
    e1 = fp.sub(v1, v0, fmt)
    e2 = fp.sub(v2, v0, fmt)
    pv = _cross(dirn, e2, fmt)
    det = _dot(e1, pv, fmt)
    tv = fp.sub(org, v0, fmt)
    un = _dot(tv, pv, fmt)
    qv = _cross(tv, e1, fmt)
    vn = _dot(dirn, qv, fmt)
    tn = _dot(e2, qv, fmt)
    r = fp.rcp(det, fmt)
    t = fp.mul(tn, r, fmt)
    u = fp.mul(un, r, fmt)
    v = fp.mul(vn, r, fmt)
    ok = (det != 0) & (u >= 0) & (v >= 0) & (fp.add(u, v, fmt) <= 1.0)
    return ok, t, u, v


def watertight_axes(dirn):
    """The watertight test's axis permutation k = (kx, ky, kz) and d's components on
    those axes: kz = axis of largest |d| (first on ties), kx, ky the next two
    cyclically, swapped when d[kz] < 0 to keep the winding."""
    ad = np.abs(dirn)
    kz = np.argmax(ad, axis=-1)
    kx = (kz + 1) % 3
    ky = (kx + 1) % 3
    dz = np.take_along_axis(dirn, kz[..., None], -1)[..., 0]
    swap = dz < 0
    kx, ky = np.where(swap, ky, kx), np.where(swap, kx, ky)
    dx = np.take_along_axis(dirn, kx[..., None], -1)[..., 0]
    dy = np.take_along_axis(dirn, ky[..., None], -1)[..., 0]
    return np.stack([kx, ky, kz], axis=-1), dx, dy, dz


def shear_constants(dirn, fmt: Format | None):
    """Per-ray constants of the watertight test, computed by the host (like 1/d):
    the axes (watertight_axes) and S = (dx/dz, dy/dz, 1/dz) rounded into fmt
    (fmt None: in float64, unrounded)."""
    k, dx, dy, dz = watertight_axes(dirn)
    with np.errstate(all="ignore"):
        if fmt is None:
            return k, np.stack([dx / dz, dy / dz, 1.0 / dz], axis=-1)
        sx = fp.div(dx, dz, fmt)
        sy = fp.div(dy, dz, fmt)
        sz = fp.rcp(dz, fmt)
    return k, np.stack([sx, sy, sz], axis=-1)


def tri_watertight(org, k, shear, v0, v1, v2, fmt: Format):
    """Watertight test (Woop, Benthin, Wald, JCGT 2013), no double-precision fallback.

    U, V, W exactly 0 together with cancellation in the working precision is a
    documented limit of the format (ROBUSTNESS T4).  u, v are the weights of v1, v2.
    """
    def perm(a):
        return np.take_along_axis(a, k, -1)

    A = perm(fp.sub(v0, org, fmt))
    B = perm(fp.sub(v1, org, fmt))
    C = perm(fp.sub(v2, org, fmt))
    sx, sy, sz = shear[..., 0], shear[..., 1], shear[..., 2]

    def shear2(P):
        return (fp.sub(P[..., 0], fp.mul(sx, P[..., 2], fmt), fmt),
                fp.sub(P[..., 1], fp.mul(sy, P[..., 2], fmt), fmt))

    ax, ay = shear2(A)
    bx, by = shear2(B)
    cx, cy = shear2(C)
    m = fp.mul
    U = fp.sub(m(cx, by, fmt), m(cy, bx, fmt), fmt)
    V = fp.sub(m(ax, cy, fmt), m(ay, cx, fmt), fmt)
    W = fp.sub(m(bx, ay, fmt), m(by, ax, fmt), fmt)
    inside = ~(((U < 0) | (V < 0) | (W < 0)) & ((U > 0) | (V > 0) | (W > 0)))
    det = fp.add(fp.add(U, V, fmt), W, fmt)
    az = m(sz, A[..., 2], fmt)
    bz = m(sz, B[..., 2], fmt)
    cz = m(sz, C[..., 2], fmt)
    T = fp.add(fp.add(m(U, az, fmt), m(V, bz, fmt), fmt), m(W, cz, fmt), fmt)
    r = fp.rcp(det, fmt)
    t = m(T, r, fmt)
    u = m(V, r, fmt)
    v = m(W, r, fmt)
    ok = inside & (det != 0) & ~np.isnan(t)
    return ok, t, u, v


def accept(ok, t, tmin, tmax, has_hit, any_hit=False):
    """The IST's per-candidate rule.  Closest hit: t >= tmin and t <= tmax before the
    first hit, t < tmax after it (tmax is then the best t).  Any hit: tmin <= t <= tmax."""
    upper = np.where(has_hit & ~np.asarray(any_hit, dtype=bool), t < tmax, t <= tmax)
    return ok & (t >= tmin) & upper


def ray_tri(org, dirn, k, shear, v0, v1, v2, num: Numerics):
    if num.tri_test == MT:
        return tri_mt(org, dirn, v0, v1, v2, num.fmt)
    return tri_watertight(org, k, shear, v0, v1, v2, num.fmt)
