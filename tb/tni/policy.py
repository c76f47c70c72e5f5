# SPDX-License-Identifier: MIT
"""How a frame's rays reach the T&I unit: the one experiment policy that `make
sim`, the benches and the tests share.

* Order: primary rays leave the ray generator in 8x8 pixel tiles in Morton order
  (`tile_order`), walked on FRONTS fronts at once (tb/tni/host.py): the Morton
  order cut into as many equal spans, a tile of each in turn; shadow rays hit by
  hit in that order, one per light, as the shader of each hit would emit them
  (`shadow_order`); reflection rays in the order of the hits that made them.
  Scanline order gives the forest 46.3 MRPS instead of 54.4 (one front).
  Why fronts: the rays in flight (512 in the default unit) come from one small
  part of the screen, whose work is now heavy on boxes (the TRVs busy, the IST
  waiting) and now on triangles, so the unit reaches the bound of each window of
  rays, not the frame's; rays from several parts of the screen mix the two.
  Measured (the unit alone, fixed memory, 1280x720 primary rays, 2026-12-18):
  forest 54.30 / 58.54 / 58.85 MRPS on 1 / 4 / 8 fronts (86.0 / 92.7 / 93.2% of
  its IST bound; DRAM bytes a ray 18.1 / 41.7 / 78.8), car 132.89 / 151.85 /
  159.56 (70.5 / 80.6 / 84.7%).
* Batching: one simulation per ray kind (and reflection bounce); a batch larger
  than the bench's ray memory (2^24 rays) runs in consecutive parts of its send
  order.
* Sizes: the bench's DRAM model and ray memory follow the scene and the largest
  batch (`frame_sizes`, checked before any ray is traced); the RTL addresses 4 GiB.
* Cores: a system of several T&I units (tni_sys) takes the send order in blocks
  of four tiles' rays (`CORE_BLOCK`, 256; on one front a 2x2 quad of the Morton
  order, 16x16 pixels, on eight a tile of four of the fronts): each core's ray
  source takes the next block when it has sent its last (tb/hdl/tb_tni.v), so the
  blocks go to the cores as they have room, not by a fixed rule.  Measured on four
  cores, forest 1280x720, LPDDR3, one front (2026-12-18): 216.68 MRPS; blocks of 64
  rays so dealt 213.73, of 512 216.78, of 1024 216.67; fixed round robin (the rule
  before) 215.12 with 64-ray blocks, 215.36 with 256, 211.55 with 1024.  On four
  and eight fronts: 234.21 and 236.97.
"""
from __future__ import annotations

import os
import sys
from pathlib import Path

import numpy as np

from model import bvh
from model.bvh import Scene
from model.rays import Rays
from model.scene import SceneSpec
from model.traverse import Result, traverse
from tb.tni.host import (CORE_BLOCK, FRONTS, MAX_RAYS_LOG2_MAX, BenchLimitError, RtlConfig, RtlRun,  # noqa: F401
                         bench_sizes, run_rays)

TILE = 8
CLASSIC_NODES_MAX = (1 << 24) - 1   # the classic node's 24-bit parent field (all ones: root)


def tile_order(width: int, height: int, tile: int = 8, fronts: int = 1) -> np.ndarray:
    """Pixel indices (row-major) in the order a ray generator walks the screen:
    tile x tile blocks, the blocks in Morton (Z) order, scanline order inside a
    block.  Neighbouring rays then share BVH nodes and triangles in the L1s.

    fronts > 1: the generator walks the Morton order on that many fronts at once,
    the order cut into as many equal spans of tiles and a tile of each span in
    turn, so that the rays in flight come from as many parts of the screen (a
    part heavy on boxes beside one heavy on triangles; the module's docstring)."""
    if fronts < 1:
        raise ValueError(f"fronts={fronts}: must be at least 1")
    y, x = np.divmod(np.arange(width * height), width)
    bx, by = x // tile, y // tile

    def spread(v):
        v = v.astype(np.uint64)
        out = np.zeros_like(v)
        for b in range(16):
            out |= ((v >> np.uint64(b)) & np.uint64(1)) << np.uint64(2 * b)
        return out
    _, rank = np.unique(spread(bx) | (spread(by) << np.uint64(1)), return_inverse=True)
    n_tiles = int(rank.max()) + 1
    front = rank * fronts // n_tiles
    first = (np.arange(fronts) * n_tiles + fronts - 1) // fronts    # each front's first tile
    key = ((rank - first[front]) * fronts + front) * (tile * tile) + (y % tile) * tile + x % tile
    return np.argsort(key, kind="stable")


def shadow_order(pixel_order: np.ndarray, primary_hit: np.ndarray, n_lights: int) -> np.ndarray:
    """Order of the shadow rays as the shader of each primary hit would emit them:
    hit by hit in the primary rays' order, one ray per light.  model/render.py
    lists them light by light, each light's in pixel order of the hits."""
    hit = np.nonzero(primary_hit)[0]
    rank = np.empty(len(pixel_order), dtype=np.int64)
    rank[pixel_order] = np.arange(len(pixel_order))
    j = np.arange(len(hit) * n_lights)
    return np.lexsort((j // len(hit), rank[hit[j % len(hit)]]))


def send_order(kind: str, n: int, spec: SceneSpec, primary_hit: np.ndarray | None,
               tile: int = TILE, fronts: int = FRONTS) -> np.ndarray | None:
    """The order the rays of one batch are sent in (None: as generated); fronts:
    tile_order's (the run's RtlConfig.fronts)."""
    if not tile:
        return None
    if kind == "primary" and n == spec.width * spec.height:
        return tile_order(spec.width, spec.height, tile, fronts)
    if kind == "shadow" and primary_hit is not None and spec.lights and \
            n == int(primary_hit.sum()) * len(spec.lights):
        return shadow_order(tile_order(spec.width, spec.height, tile, fronts), primary_hit,
                            len(spec.lights))
    return None


def max_batch(spec: SceneSpec) -> int:
    """The largest batch a frame of the scene can send: its shadow rays (one per
    light per pixel) or its primary rays."""
    return spec.width * spec.height * max(1, len(spec.lights))


def check_nodes(spec: SceneSpec, scene: Scene):
    """Before the memory image is encoded: node indices its fields cannot hold."""
    if scene.classic.n > CLASSIC_NODES_MAX:
        raise BenchLimitError(f"{spec.name}: {scene.classic.n} classic BVH nodes exceed the "
                              f"{CLASSIC_NODES_MAX} the 24-bit parent field indexes")


def frame_sizes(cfg: RtlConfig, spec: SceneSpec, scene: Scene, image: bvh.MemoryImage) -> RtlConfig:
    """cfg with the bench memories sized for a frame of the scene; one clear error
    (BenchLimitError) before any ray is traced if the scene cannot be held."""
    check_nodes(spec, scene)
    try:
        return bench_sizes(cfg, len(image.words), max_batch(spec))
    except BenchLimitError as e:
        raise BenchLimitError(f"{spec.name}: {e}") from None


def merge_runs(parts: list[tuple[np.ndarray, RtlRun]], n: int) -> Result:
    """The RTL's hits of a batch run in parts: (ray indices of the part, its run)."""
    if len(parts) == 1 and np.array_equal(parts[0][0], np.arange(n)):
        return parts[0][1].result
    hit = np.zeros(n, dtype=bool)
    prim = np.full(n, -1, dtype=np.int64)
    t, u, v = np.zeros(n), np.zeros(n), np.zeros(n)
    counters: dict = {}
    for sel, r in parts:
        hit[sel], prim[sel] = r.result.hit, r.result.prim
        t[sel], u[sel], v[sel] = r.result.t, r.result.u, r.result.v
        for k, val in r.counters.items():
            counters[k] = counters.get(k, 0) + val
    return Result(hit, prim, t, u, v, counters)


def run_batch(scene: Scene, rays: Rays, cfg: RtlConfig, work: Path, *, image, order=None,
              label: str = "rays", trace: bool = True, progress: bool = False,
              part_rays: int | None = None, **kw) -> tuple[Result, list[RtlRun]]:
    """One batch through the RTL, in parts of at most the bench's ray memory (or
    part_rays), each part consecutive in send order.  Returns the RTL's hits
    (model counters are in each run) and the runs."""
    n = len(rays)
    order = np.arange(n) if order is None else np.asarray(order, dtype=np.int64)
    most = part_rays or 1 << (cfg.max_rays_log2 if cfg.max_rays_log2 is not None
                              else MAX_RAYS_LOG2_MAX)
    parts = []
    for lo in range(0, n, most):
        sel = np.sort(order[lo:lo + most])            # this part's rays ...
        rank = np.empty(n, dtype=np.int64)
        rank[sel] = np.arange(len(sel))
        whole = len(sel) == n
        r = run_rays(scene, rays if whole else rays.subset(sel), cfg, work, image=image,
                     trace=trace, progress=progress, label=label if whole else f"{label}-{lo}",
                     order=rank[order[lo:lo + most]], **kw)    # ... sent in `order`
        parts.append((sel, r))
    return merge_runs(parts, n), [r for _, r in parts]


class FrameTracer:
    """The tracer `model.render.render` calls, simulating each ray kind through the
    RTL in the policy's order and checking it against the model.

    only: the kinds to simulate (the others are traced by the model alone, for the
    rays that follow from them).  runs: kind -> [RtlRun]."""

    def __init__(self, spec: SceneSpec, scene: Scene, cfg: RtlConfig, work: Path, *, image,
                 trace: bool = True, only=None, progress: bool = True, workers: int | None = None,
                 log=sys.stderr, **kw):
        self.spec, self.scene, self.cfg, self.work = spec, scene, cfg, Path(work)
        self.image, self.trace, self.only, self.progress = image, trace, only, progress
        self.workers = workers or os.cpu_count() or 1
        self.log, self.kw = log, kw
        self.runs: dict = {}
        self.primary_hit = None
        self.model_only: dict = {}

    def __call__(self, rays: Rays, kind: str) -> Result:
        if self.only is not None and kind not in self.only:
            if self.log:
                print(f"{kind:>10}: {len(rays)} rays, model only", file=self.log)
            res = traverse(self.cfg.arch, self.scene, rays, self.cfg.numerics(),
                           self.cfg.stack_depth, workers=self.workers)
            self.model_only.setdefault(kind, []).append(res)
        else:
            if self.log:
                print(f"{kind:>10}: {len(rays)} rays through the RTL ({self.cfg.sim})",
                      file=self.log)
            order = send_order(kind, len(rays), self.spec, self.primary_hit, fronts=self.cfg.fronts)
            k = len(self.runs.get(kind, []))
            res, runs = run_batch(self.scene, rays, self.cfg, self.work, image=self.image,
                                  order=order, label=kind if not k else f"{kind}{k}",
                                  trace=self.trace, progress=self.progress, **self.kw)
            self.runs.setdefault(kind, []).extend(runs)
            if self.log:
                for r in runs:
                    for m in r.first_mismatches[:5]:
                        print(f"  mismatch: {m}", file=self.log)
            # hits from the RTL; the model's counters for the model-side figures
            mc: dict = {}
            for r in runs:
                for key, v in r.model.counters.items():
                    mc[key] = mc.get(key, 0) + v
            res = Result(res.hit, res.prim, res.t, res.u, res.v, mc)
        if kind == "primary" and self.primary_hit is None:
            self.primary_hit = res.hit
        return res


class _KindDone(Exception):
    """Raised by run_kind's tracer once the kind it simulates is done."""


def run_kind(spec: SceneSpec, scene: Scene, cfg: RtlConfig, work: Path, kind: str, *, image,
             trace: bool, workers: int | None = None, progress: bool = False) -> list:
    """One ray kind of a frame through the RTL, as make sim would send it (the kinds
    before it traced by the model alone, to generate it); the frame stops there.
    Returns its runs (RtlRun)."""
    from model import render
    tracer = FrameTracer(spec, scene, cfg, work, image=image, trace=trace, only={kind},
                         progress=progress, workers=workers, log=None)

    def until_done(rays, k):
        r = tracer(rays, k)
        if k == kind:
            raise _KindDone
        return r

    try:
        render.render(spec, cfg.fmt, until_done, cfg.box_fmt)
    except _KindDone:
        pass
    if not tracer.runs.get(kind):
        raise ValueError(f"{spec.name}: the scene has no {kind} rays")
    return tracer.runs[kind]
