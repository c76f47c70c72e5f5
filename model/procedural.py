# SPDX-License-Identifier: MIT
"""Seeded, deterministic procedural scenes.

Each generator returns ``(tris, material_names)``: an (n, 3, 3) float64 array and
an (n,) object array of material names.  ``forest`` and ``car`` stand in for the
paper's Fairy Forest (~174K triangles, two lights) and Ferrari (~210K triangles,
one light); the rest are small scenes for the default run and for tests.
"""
from __future__ import annotations

import math

import numpy as np


def _tag(tris: np.ndarray, name: str):
    return tris, np.array([name] * len(tris), dtype=object)


def _join(*parts):
    return (np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts]))


def uv_mesh(fn, nu: int, nv: int, wrap_u: bool = True) -> np.ndarray:
    """Triangles of the parametric surface fn(u, v) -> (..., 3), u, v in [0, 1]."""
    u = np.linspace(0.0, 1.0, nu + 1)
    v = np.linspace(0.0, 1.0, nv + 1)
    uu, vv = np.meshgrid(u, v, indexing="ij")
    p = fn(uu, vv)
    if wrap_u:
        p[-1] = p[0]  # exact seam
    a, b = p[:-1, :-1], p[1:, :-1]
    c, d = p[1:, 1:], p[:-1, 1:]
    t1 = np.stack([a, b, c], axis=2).reshape(-1, 3, 3)
    t2 = np.stack([a, c, d], axis=2).reshape(-1, 3, 3)
    return np.concatenate([t1, t2])


def sphere(center, r: float, nu: int = 24, nv: int = 12) -> np.ndarray:
    c = np.asarray(center, dtype=np.float64)

    def f(u, v):
        th = 2 * np.pi * u
        ph = np.pi * v
        return c + r * np.stack([np.sin(ph) * np.cos(th), np.cos(ph), np.sin(ph) * np.sin(th)], -1)

    t = uv_mesh(f, nu, nv)
    # drop the zero-area triangles at the poles
    area = np.linalg.norm(np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]), axis=1)
    return t[area > 1e-12 * r * r]


def frustum(base, r0: float, r1: float, h: float, n: int = 12) -> np.ndarray:
    b = np.asarray(base, dtype=np.float64)

    def f(u, v):
        th = 2 * np.pi * u
        r = r0 + (r1 - r0) * v
        return b + np.stack([r * np.cos(th), h * v, r * np.sin(th)], -1)

    return uv_mesh(f, n, 1)


def box(lo, hi) -> np.ndarray:
    lo = np.asarray(lo, dtype=np.float64)
    hi = np.asarray(hi, dtype=np.float64)
    c = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], dtype=np.float64)
    v = lo + c * (hi - lo)
    f = [(0, 1, 3), (0, 3, 2), (4, 6, 7), (4, 7, 5), (0, 4, 5), (0, 5, 1),
         (2, 3, 7), (2, 7, 6), (0, 2, 6), (0, 6, 4), (1, 5, 7), (1, 7, 3)]
    return v[np.array(f)]


def grid(size: float, n: int, y: float = 0.0, height=None, center=(0.0, 0.0)) -> np.ndarray:
    cx, cz = center

    def f(u, v):
        x = cx + (u - 0.5) * size
        z = cz + (v - 0.5) * size
        yy = y + (height(x, z) if height else 0.0 * x)
        return np.stack([x, yy, z], -1)

    return uv_mesh(f, n, n, wrap_u=False)


def torus(center, axis_x: bool, R: float, r: float, nu: int, nv: int) -> np.ndarray:
    c = np.asarray(center, dtype=np.float64)

    def f(u, v):
        a = 2 * np.pi * u
        b = 2 * np.pi * v
        rr = R + r * np.cos(b)
        p = np.stack([r * np.sin(b), rr * np.cos(a), rr * np.sin(a)], -1)
        if not axis_x:
            p = p[..., [1, 2, 0]]
        return c + p

    t = uv_mesh(f, nu, nv)
    return t


def figure(pos, rng, scale: float = 1.0) -> np.ndarray:
    """A low-poly standing person: legs, body, arms, head."""
    x, y, z = pos
    s = scale
    parts = [
        frustum((x - 0.12 * s, y, z), 0.07 * s, 0.09 * s, 0.8 * s, 10),
        frustum((x + 0.12 * s, y, z), 0.07 * s, 0.09 * s, 0.8 * s, 10),
        frustum((x, y + 0.8 * s, z), 0.22 * s, 0.18 * s, 0.65 * s, 14),
        frustum((x - 0.3 * s, y + 0.85 * s, z), 0.05 * s, 0.06 * s, 0.55 * s, 8),
        frustum((x + 0.3 * s, y + 0.85 * s, z), 0.05 * s, 0.06 * s, 0.55 * s, 8),
        sphere((x, y + 1.62 * s, z), 0.15 * s, 16, 10),
    ]
    return np.concatenate(parts)


def forest(seed: int = 1, trees: int = 52, leaves: int = 2850, ground: int = 110,
           figures: int = 5, size: float = 60.0, clearing: float = 9.0):
    """Forest clearing: rolling ground, trees with dense leaf crowns, figures."""
    if trees < 0 or leaves < 1 or ground < 1 or figures < 0:
        raise ValueError("trees, figures >= 0 and leaves, ground >= 1")
    rng = np.random.default_rng(seed)

    def height(x, z):
        return 0.35 * np.sin(0.21 * x) * np.cos(0.17 * z) + 0.15 * np.sin(0.5 * x + 0.3 * z)

    parts = [_tag(grid(size, ground, 0.0, height), "ground")]
    placed = 0
    trunks, crowns = [], []
    while placed < trees:
        x, z = rng.uniform(-size * 0.45, size * 0.45, 2)
        if math.hypot(x, z) < clearing:
            continue
        y0 = float(height(x, z)) - 0.1
        h = rng.uniform(3.5, 7.0)
        r = rng.uniform(0.15, 0.3)
        trunks.append(frustum((x, y0, z), r, r * 0.6, h, 10))
        # leaf crown: many small triangles, denser towards the crown's surface
        cy = y0 + h * rng.uniform(0.8, 1.0)
        rad = np.array([rng.uniform(1.3, 2.2), rng.uniform(1.4, 2.6), rng.uniform(1.3, 2.2)])
        d = rng.normal(size=(leaves, 3))
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        c = np.array([x, cy, z]) + d * rad * rng.uniform(0.55, 1.0, (leaves, 1)) ** 0.5
        a = rng.normal(size=(leaves, 3))
        a /= np.linalg.norm(a, axis=1, keepdims=True)
        b = np.cross(a, rng.normal(size=(leaves, 3)))
        b /= np.linalg.norm(b, axis=1, keepdims=True) + 1e-12
        sz = rng.uniform(0.12, 0.22, (leaves, 1))
        crowns.append(np.stack([c + a * sz, c + b * sz, c - (a + b) * sz * 0.6], axis=1))
        placed += 1
    if trunks:
        parts.append(_tag(np.concatenate(trunks), "bark"))
        parts.append(_tag(np.concatenate(crowns), "leaf"))
    figs = []
    for i in range(figures):
        ang = 2 * math.pi * i / max(figures, 1) + rng.uniform(-0.3, 0.3)
        rr = rng.uniform(1.0, clearing * 0.6)
        x, z = rr * math.cos(ang), rr * math.sin(ang)
        figs.append(figure((x, float(height(x, z)) - 0.05, z), rng, rng.uniform(0.9, 1.1)))
    if figs:
        parts.append(_tag(np.concatenate(figs), "figure"))
    return _join(*parts)


def car(seed: int = 1, body_u: int = 430, body_v: int = 220, wheel: int = 48,
        ground: int = 80):
    """A car with curved body panels, four wheels and headlights on a ground plane."""
    rng = np.random.default_rng(seed)
    L, W, H = 2.3, 0.95, 0.55
    jitter = rng.uniform(0.98, 1.02)

    def body(u, v):
        th = 2 * np.pi * u          # around the long axis
        ph = np.pi * (v - 0.5)      # front to back
        cu, su = np.cos(th), np.sin(th)
        cp, sp = np.cos(ph), np.sin(ph)
        e = 0.35  # superellipse exponent: flat panels, rounded edges
        x = L * np.sign(sp) * np.abs(sp) ** e
        ring = np.abs(cp) ** e
        y = H * np.sign(su) * np.abs(su) ** e * ring
        z = W * np.sign(cu) * np.abs(cu) ** e * ring
        # cabin: raise the top in the middle third, wheel arches lower the sides
        top = np.clip(su, 0, None)
        cabin = 0.42 * jitter * np.exp(-((x + 0.15) / 0.85) ** 4) * top ** 2
        y = y + cabin + 0.62
        return np.stack([x, y, z], -1)

    parts = [_tag(uv_mesh(body, body_u, body_v), "paint")]
    wheels = []
    for x in (-1.45, 1.45):
        for zs in (-1, 1):
            wheels.append(torus((x, 0.36, zs * 0.86), False, 0.24, 0.12, wheel, wheel // 2))
    parts.append(_tag(np.concatenate(wheels), "tyre"))
    lights = [sphere((2.22, 0.72, zs * 0.55), 0.09, 24, 12) for zs in (-1, 1)]
    parts.append(_tag(np.concatenate(lights), "chrome"))
    parts.append(_tag(grid(14.0, ground, 0.0), "ground"))
    return _join(*parts)


def spheres(seed: int = 1, ground: int = 20, res: int = 32):
    """Default scene: three spheres on a floor (a few thousand triangles)."""
    parts = [_tag(grid(8.0, ground, 0.0), "ground"),
             _tag(sphere((-1.3, 0.8, 0.0), 0.8, res, res // 2), "red"),
             _tag(sphere((0.5, 0.6, 0.9), 0.6, res, res // 2), "mirror"),
             _tag(sphere((1.2, 0.5, -1.0), 0.5, res, res // 2), "blue")]
    return _join(*parts)


def cube(seed: int = 1, size: float = 1.0):
    return _tag(box([-size / 2] * 3, [size / 2] * 3), "default")


def random_tris(seed: int = 1, n: int = 1000, spread: float = 10.0, size: float = 0.5):
    if n < 1:
        raise ValueError("n must be >= 1")
    rng = np.random.default_rng(seed)
    c = rng.uniform(-spread, spread, (n, 1, 3))
    return _tag(c + rng.normal(0, size, (n, 3, 3)), "default")


GENERATORS = {"forest": forest, "car": car, "spheres": spheres, "cube": cube,
              "random": random_tris}


def _sphere_count(nu: int, nv: int) -> int:
    return 2 * nu * nv - 2 * nu          # the zero-area triangles at the poles dropped


FIGURE_TRIS = 2 * (10 + 10 + 14 + 8 + 8) + _sphere_count(16, 10)


# triangle counts of each generator from its parameters, without generating
# (a scene too large for the unit is refused before any work; tests check these)
COUNTS = {
    "forest": lambda seed=1, trees=52, leaves=2850, ground=110, figures=5, **_:
        2 * ground * ground + trees * (2 * 10 + leaves) + figures * FIGURE_TRIS,
    "car": lambda seed=1, body_u=430, body_v=220, wheel=48, ground=80:
        2 * body_u * body_v + 4 * 2 * wheel * (wheel // 2) + 2 * _sphere_count(24, 12)
        + 2 * ground * ground,
    "spheres": lambda seed=1, ground=20, res=32: 2 * ground * ground + 3 * _sphere_count(res, res // 2),
    "cube": lambda seed=1, size=1.0: 12,
    "random": lambda seed=1, n=1000, **_: n,
}
