# SPDX-License-Identifier: MIT
"""Ray generation per effect, shading and the PNG: the host side of the T&I unit.

The scene decides which rays exist (DESIGN section 8):
* primary rays, one per pixel, always (closest hit);
* one shadow ray (any hit) per light per primary hit, only when the scene has lights;
* reflection rays (closest hit) from hits on reflective materials, only when the
  scene sets [render] max_depth > 0, bounce after bounce up to that depth.
Reflection hits are shaded without shadow rays (shadows are for primary hits).

Self-intersection (ROBUSTNESS T9): secondary rays start at the hit point with a
tmin offset; they do not skip their own primitive.  Shadow rays point at the light
with an unnormalised direction (t = 1 at the light), tmin = TMIN_REL, tmax = 1 -
TMIN_REL; reflection rays are unit length with tmin = TMIN_REL * scene diagonal.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from .fp import Format
from .rays import ANY, CLOSEST, Rays, make_rays
from .scene import SceneSpec
from .traverse import Result

Tracer = Callable[[Rays, str], Result]  # (rays, kind name) -> Result


def tmin_rel(fmt: Format | None) -> float:
    """Secondary rays' tmin, relative: 16 units of the format's roundoff, at least
    1e-4 (fmt None, float64: 1e-4)."""
    return max(1e-4, 16.0 * fmt.eps) if fmt is not None else 1e-4


def camera_rays(spec: SceneSpec, fmt: Format | None,
                box_fmt: Format | None = None) -> tuple[Rays, np.ndarray, np.ndarray]:
    """Primary rays rounded into the formats (make_rays), with their origins and
    directions."""
    o, d = camera_rays64(spec)
    rays = make_rays(o, d, 0.0, np.inf, CLOSEST, fmt, box_fmt)
    return rays, rays.org, rays.dir


def camera_rays64(spec: SceneSpec) -> tuple[np.ndarray, np.ndarray]:
    """Origins and unit directions of the primary rays in float64, one per pixel in
    row-major order, before any rounding (what the FP64 reference traces)."""
    cam = spec.camera
    f = cam.look_at - cam.eye
    f = f / np.linalg.norm(f)
    r = np.cross(f, cam.up)
    if np.linalg.norm(r) == 0:
        r = np.cross(f, np.array([0.0, 0.0, 1.0]))
    r = r / np.linalg.norm(r)
    u = np.cross(r, f)
    w, h = spec.width, spec.height
    th = math.tan(math.radians(cam.fov) / 2)
    xs = (2 * (np.arange(w) + 0.5) / w - 1) * th * (w / h)
    ys = (1 - 2 * (np.arange(h) + 0.5) / h) * th
    X, Y = np.meshgrid(xs, ys)  # row-major: pixel order
    d = f + X[..., None] * r + Y[..., None] * u
    d = (d / np.linalg.norm(d, axis=-1, keepdims=True)).reshape(-1, 3)
    return np.broadcast_to(np.asarray(cam.eye, dtype=np.float64), d.shape), d


@dataclass
class Frame:
    image: np.ndarray                     # (h, w, 3) float in 0..1
    primary: Result
    primary_rays: Rays
    by_kind: dict = field(default_factory=dict)  # kind -> list[Result]
    rays_by_kind: dict = field(default_factory=dict)  # kind -> ray count


def _normals(spec: SceneSpec, prim: np.ndarray, d: np.ndarray) -> np.ndarray:
    tri = spec.tris[prim]
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    ln = np.linalg.norm(n, axis=1, keepdims=True)
    n = n / np.where(ln > 0, ln, 1.0)
    flip = np.sum(n * d, axis=1) > 0
    return np.where(flip[:, None], -n, n)


def _local_shade(spec: SceneSpec, prim, n, vis_sum):
    albedo = np.array([m.color for m in spec.materials])[spec.mat[prim]]
    return albedo * (0.12 + 0.88 * vis_sum[:, None])


def render(spec: SceneSpec, fmt: Format | None, tracer: Tracer,
           box_fmt: Format | None = None) -> Frame:
    """Generate the rays the scene calls for, trace them with ``tracer``, shade.
    fmt None: every ray in float64, unrounded (for the FP64 reference); box_fmt
    the rays' box fields' format (make_rays)."""
    rays, o, d = camera_rays(spec, fmt, box_fmt)
    npx = len(rays)
    res = tracer(rays, "primary")
    frame = Frame(np.zeros((spec.height, spec.width, 3)), res, rays,
                  {"primary": [res]}, {"primary": npx})
    sky = np.array([0.55, 0.7, 0.9])
    color = np.tile(sky, (npx, 1))
    hit = np.nonzero(res.hit)[0]
    if len(hit):
        prim = res.prim[hit]
        p = o[hit] + res.t[hit, None] * d[hit]
        n = _normals(spec, prim, d[hit])
        vis = np.zeros(len(hit))
        if spec.lights:
            tm = tmin_rel(fmt)
            parts, lam = [], []
            for lt in spec.lights:
                ld = lt.position - p
                dist = np.linalg.norm(ld, axis=1)
                cosang = np.sum(n * ld, axis=1) / np.where(dist > 0, dist, 1.0)
                parts.append(make_rays(p, ld, tm, 1.0 - tm, ANY, fmt, box_fmt))
                lam.append(np.clip(cosang, 0.0, None) * lt.intensity)
            srays = Rays.concat(parts)
            sres = tracer(srays, "shadow")
            frame.by_kind["shadow"] = [sres]
            frame.rays_by_kind["shadow"] = len(srays)
            lit = ~sres.hit.reshape(len(spec.lights), len(hit))
            vis = np.sum(np.array(lam) * lit, axis=0) / max(1.0, sum(
                lt.intensity for lt in spec.lights) * 0.8)
        else:
            # no lights: headlight shading, and no shadow rays exist
            vis = np.clip(-np.sum(n * d[hit], axis=1), 0.0, None)
        color[hit] = _local_shade(spec, prim, n, vis)
        # reflections, bounce by bounce
        refl = np.array([m.reflect for m in spec.materials])
        src = hit                      # pixel of every live reflection path
        weight = np.ones(len(hit))
        cur_prim, cur_p, cur_n, cur_d = prim, p, n, d[hit]
        for depth in range(1, spec.max_depth + 1):
            k = refl[spec.mat[cur_prim]]
            m = k > 0
            if not m.any():
                break
            rd = cur_d[m] - 2 * np.sum(cur_d[m] * cur_n[m], axis=1, keepdims=True) * cur_n[m]
            rd /= np.linalg.norm(rd, axis=1, keepdims=True)
            rr = make_rays(cur_p[m], rd, tmin_rel(fmt) * spec.diagonal, np.inf, CLOSEST, fmt, box_fmt)
            rres = tracer(rr, "reflection")
            frame.by_kind.setdefault("reflection", []).append(rres)
            frame.rays_by_kind["reflection"] = frame.rays_by_kind.get("reflection", 0) + len(rr)
            pix = src[m]
            w = weight[m] * k[m]
            rc = np.tile(sky, (len(rr), 1))
            rh = np.nonzero(rres.hit)[0]
            if len(rh):
                rp = rres.prim[rh]
                rn = _normals(spec, rp, rr.dir[rh])
                rc[rh] = _local_shade(spec, rp, rn, np.clip(-np.sum(rn * rr.dir[rh], 1), 0, None))
            color[pix] = color[pix] * (1 - w[:, None]) + rc * w[:, None]
            src, weight = pix[rh], w[rh]
            cur_prim, cur_d = rres.prim[rh], rr.dir[rh]
            cur_p = rr.org[rh] + rres.t[rh, None] * rr.dir[rh]
            cur_n = _normals(spec, cur_prim, cur_d)
    frame.image = np.clip(color, 0, 1).reshape(spec.height, spec.width, 3)
    return frame


def to_srgb8(image: np.ndarray) -> np.ndarray:
    """The 8-bit pixels write_png stores (gamma 2.2)."""
    return (np.clip(image, 0, 1) ** (1 / 2.2) * 255 + 0.5).astype(np.uint8)


def write_png(path, image: np.ndarray):
    from PIL import Image
    Image.fromarray(to_srgb8(image), "RGB").save(path)
