# SPDX-License-Identifier: MIT
"""Binned-SAH BVH build, the two-BVH and classic layouts, and the memory image.

The build is breadth first and vectorised over all nodes of a level, so a 200K
triangle scene builds in seconds (spatial splits: tens of seconds).  Node
numbering is breadth first, which puts the two children of every node next to
each other (classic layout: right = left + 1); the triangles (references, with
spatial splits) are laid out depth first, which keeps sibling leaves' primitives
contiguous (two-BVH merged leaf lists).  docs/bvh.md has the build's options.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from . import fp, layout
from .fp import FP32, Format
from .layout import NULL

INF = np.inf


@dataclass
class ClassicBVH:
    """Binary BVH; node 0 is the root.  Leaves have count > 0."""

    bmin: np.ndarray     # (n, 3) float64, values of the active format
    bmax: np.ndarray
    child: np.ndarray    # left child (inner) or first primitive (leaf)
    count: np.ndarray    # 0 = inner
    parent: np.ndarray   # NULL at the root

    @property
    def n(self) -> int:
        return len(self.count)

    def depth(self) -> int:
        d = np.zeros(self.n, dtype=np.int64)
        for i in range(1, self.n):  # breadth-first: parents precede children
            d[i] = d[self.parent[i]] + 1
        return int(d.max()) if self.n else 0


@dataclass
class TwoBVH:
    """Two-BVH (paper Figure 7): one node per inner node of the classic BVH."""

    lmin: np.ndarray
    lmax: np.ndarray
    rmin: np.ndarray
    rmax: np.ndarray
    lchild: np.ndarray
    rchild: np.ndarray
    lnum: np.ndarray
    rnum: np.ndarray
    parent: np.ndarray

    @property
    def n(self) -> int:
        return len(self.lnum)


@dataclass(frozen=True)
class Build:
    """How the hierarchy is built: the scene file's [bvh] table (docs/bvh.md).

    leaf_size   the most triangles a leaf holds;
    pass_cost   None: split every node of more than leaf_size triangles (binned SAH
                for the plane); a number: the cost of one TRV pass through a node
                against one triangle test, and a node stays a leaf where the
                surface area heuristic prices it no dearer than its best split;
    spatial     spatial splits (build_classic): the extra triangle references
                allowed, as a fraction of the triangles (0: object splits only);
    drop_degenerate  leave out triangles of exactly zero area (they are never hit
                by either triangle test: det = 0)."""

    leaf_size: int = 4
    pass_cost: float | None = None
    spatial: float = 0.0
    drop_degenerate: bool = False

    def __post_init__(self):
        if not 1 <= self.leaf_size <= 255:
            raise ValueError(f"leaf_size={self.leaf_size}: must be in 1..255")
        if self.pass_cost is not None and not (0 <= self.pass_cost < INF):
            raise ValueError(f"pass_cost={self.pass_cost}: must be a number >= 0")
        if not 0 <= self.spatial <= 4:
            raise ValueError(f"spatial={self.spatial}: must be in 0..4")

    def describe(self) -> str:
        parts = [f"leaves <= {self.leaf_size}"]
        parts.append("split to the leaf size" if self.pass_cost is None
                     else f"SAH leaves, pass cost {self.pass_cost:g}")
        if self.spatial:
            parts.append(f"spatial splits up to {self.spatial:g}x more references")
        if self.drop_degenerate:
            parts.append("zero-area dropped")
        return ", ".join(parts)


def parse_build(text: str, base: Build) -> Build:
    """Build options from 'key=value,...' over base (the scene file's [bvh]):
    leaf_size=N, pass_cost=X (or none), spatial=X, drop_degenerate=0|1.
    Raises ValueError naming what is wrong."""
    kw = {}
    for item in filter(None, (t.strip() for t in text.split(","))):
        key, eq, val = item.partition("=")
        try:
            if not eq:
                raise ValueError
            if key == "leaf_size":
                kw[key] = int(val)
            elif key == "pass_cost":
                kw[key] = None if val == "none" else float(val)
            elif key == "spatial":
                kw[key] = float(val)
            elif key == "drop_degenerate":
                if val not in ("0", "1"):
                    raise ValueError
                kw[key] = val == "1"
            else:
                raise KeyError
        except KeyError:
            raise ValueError(f"unknown option {key!r} "
                             "(leaf_size, pass_cost, spatial, drop_degenerate)") from None
        except ValueError:
            raise ValueError(f"{item!r} is not key=value with a valid value") from None
    return replace(base, **kw)


@dataclass
class Scene:
    """What the T&I unit sees: triangles (in BVH order) and both hierarchies."""

    fmt: Format           # the triangle format
    tris: np.ndarray      # (n, 3, 3) float64 vertices in the format, BVH order
    prim_id: np.ndarray   # original primitive id of every triangle
    classic: ClassicBVH
    two: TwoBVH
    leaf_size: int
    box_fmt: Format | None = None  # the node boxes' format; None: fmt
    storage: str = "full"          # the memory image's layout (model/layout.py STORAGES)
    quant: "QuantNodes | None" = None   # the two-BVH's quantized child boxes (box_quant > 0)
    build: Build = field(default_factory=Build)
    dropped: int = 0      # zero-area triangles left out (build.drop_degenerate)
    triangles: int = 0    # the input's triangles (tris holds references: spatial splits repeat some)

    @property
    def box_quant(self) -> int:
        return 0 if self.quant is None else self.quant.bits

    @property
    def bfmt(self) -> Format:
        return self.fmt if self.box_fmt is None else self.box_fmt


def _segments(starts: np.ndarray, counts: np.ndarray) -> np.ndarray:
    """Concatenation of ranges [s, s + c) (vectorised)."""
    total = int(counts.sum())
    if total == 0:
        return np.zeros(0, dtype=np.int64)
    offs = np.cumsum(counts) - counts
    idx = np.arange(total, dtype=np.int64) - np.repeat(offs - starts, counts)
    return idx


def _area(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    e = np.maximum(hi - lo, 0.0)
    e = np.where(np.isfinite(e), e, 0.0)
    return e[..., 0] * e[..., 1] + e[..., 1] * e[..., 2] + e[..., 2] * e[..., 0]


def degenerate(tris: np.ndarray) -> np.ndarray:
    """Triangles of exactly zero area (collinear or coincident vertices), judged
    exactly: the edges' differences are exact in float64 for the formats' values,
    and the cross product is 0 only where both of its products are equal."""
    e1 = tris[:, 1] - tris[:, 0]
    e2 = tris[:, 2] - tris[:, 0]
    exact = np.all((tris[:, 0] + e1 == tris[:, 1]) & (tris[:, 0] + e2 == tris[:, 2]), axis=1)
    zero = np.ones(len(tris), dtype=bool)
    for a, b in ((1, 2), (2, 0), (0, 1)):
        zero &= e1[:, a] * e2[:, b] == e1[:, b] * e2[:, a]
    return exact & zero


SPATIAL_ALPHA = 1e-5   # spatial splits where the object split's sides overlap more (x the scene's area)


def _slab_boxes(tris, lo, hi, axis, a, b):
    """Per reference, the box of its triangle's part within the slab a <= x <= b on
    axis (an array per reference), within the reference's own box (lo, hi): the
    vertices inside the slab and the edges' crossings of its two planes, the
    crossings widened by a few float64 ulps (computed, not exact).  An empty part
    gives lo > hi."""
    n = len(tris)
    rows = np.arange(n)
    v = [tris[:, i] for i in range(3)]
    x = [vi[rows, axis] for vi in v]
    blo = np.full((n, 3), INF)
    bhi = np.full((n, 3), -INF)
    for vi, xi in zip(v, x):
        m = ((xi >= a) & (xi <= b))[:, None]
        blo = np.minimum(blo, np.where(m, vi, INF))
        bhi = np.maximum(bhi, np.where(m, vi, -INF))
    clo = np.full((n, 3), INF)
    chi = np.full((n, 3), -INF)
    hit_a = np.zeros(n, dtype=bool)
    hit_b = np.zeros(n, dtype=bool)
    for i, j in ((0, 1), (1, 2), (2, 0)):
        d = v[j] - v[i]
        for plane, hit in ((a, hit_a), (b, hit_b)):
            dp, dq = x[i] - plane, x[j] - plane
            cross = dp * dq < 0
            hit |= cross
            t = np.where(cross, dp / np.where(cross, dp - dq, 1.0), 0.0)
            pt = v[i] + t[:, None] * d
            m = cross[:, None]
            clo = np.minimum(clo, np.where(m, pt, INF))
            chi = np.maximum(chi, np.where(m, pt, -INF))
    pad = 2.0 ** -40 * (np.abs(clo) + np.abs(chi) + (hi - lo))
    pad = np.where(np.isfinite(pad), pad, 0.0)
    pad[rows, axis] = 0.0                      # the planes themselves are exact
    clo[rows, axis] = np.where(hit_a, a, np.where(hit_b, b, INF))
    chi[rows, axis] = np.where(hit_b, b, np.where(hit_a, a, -INF))
    return (np.maximum(np.minimum(blo, clo - pad), lo),
            np.minimum(np.maximum(bhi, chi + pad), hi))


def _reduce_bins(key, size, lo, hi):
    """Per bin key in [0, size): the union of the boxes (lo, hi) that fall in it."""
    blo = np.full((size, 3), INF)
    bhi = np.full((size, 3), -INF)
    np.minimum.at(blo, key, lo)
    np.maximum.at(bhi, key, hi)
    return blo, bhi


def _sweep(blo, bhi, n_left, n_right):
    """The least SAH sum A_L n_L + A_R n_R over the bins-1 planes between bins
    (ni, bins, 3), with the references each side given (INF where every plane
    leaves a side empty): (sum, plane index, the sides' overlap area) per node."""
    l_lo = np.minimum.accumulate(blo, axis=1)[:, :-1]
    l_hi = np.maximum.accumulate(bhi, axis=1)[:, :-1]
    r_lo = np.minimum.accumulate(blo[:, ::-1], axis=1)[:, ::-1][:, 1:]
    r_hi = np.maximum.accumulate(bhi[:, ::-1], axis=1)[:, ::-1][:, 1:]
    sah = _area(l_lo, l_hi) * n_left + _area(r_lo, r_hi) * n_right
    sah = np.where((n_left > 0) & (n_right > 0), sah, INF)
    j = np.argmin(sah, axis=1)
    r = np.arange(len(j))
    # the two sides' overlap at the best plane (0 where they are apart)
    overlap = _area(np.maximum(l_lo[r, j], r_lo[r, j]), np.minimum(l_hi[r, j], r_hi[r, j]))
    return sah[r, j], j, overlap


def build_classic(tris: np.ndarray, leaf_size: int = 4, bins: int = 16,
                  cost: tuple[float, float] | None = None, spatial: float = 0.0):
    """Binned SAH build over triangle references.  Returns (ClassicBVH, order),
    order the triangle of every reference in leaf order (a permutation of the
    triangles when spatial is 0).

    cost None splits every node of more than leaf_size triangles.  cost (c_pass,
    c_tri) decides by the surface area heuristic whether to split: a node of n <=
    leaf_size references stays a leaf when n c_tri <= c_pass + c_tri (A_L n_L +
    A_R n_R) / A for its best split (c_pass: one TRV pass through the node; c_tri:
    one triangle test).

    spatial > 0 adds spatial splits (Stich, Friedrich and Dietrich 2009, SBVH):
    at every node the binned object split competes with a split at a plane of
    bins equal slabs of the node's box, where a triangle crossing the plane goes
    to both sides as two references with the boxes of its two parts; the cheaper
    one by the heuristic is taken while the extra references stay within spatial
    x the triangles.  Every reference keeps its whole triangle, so the triangle
    test, and the answer, are those of the triangle; the boxes of its references
    together cover it."""
    if leaf_size < 1 or leaf_size > 255:
        raise ValueError(f"leaf_size={leaf_size}: must be in 1..255")
    if cost is not None and not (cost[0] >= 0 and cost[1] > 0):
        raise ValueError(f"cost={cost}: needs c_pass >= 0 and c_tri > 0")
    n = len(tris)
    if n == 0:
        raise ValueError("no triangles")
    budget = int(spatial * n)
    root_area = None
    # references of the current level's nodes, grouped by node
    r_tri = np.arange(n, dtype=np.int64)
    r_lo, r_hi = tris.min(axis=1), tris.max(axis=1)
    lv_count = np.array([n])
    lv_parent = np.array([NULL], dtype=np.int64)
    bmin, bmax, child, count, parent, levels = [], [], [], [], [], []
    leaf_ids, leaf_refs = [], []
    next_id = 0
    while len(lv_count):
        m = len(lv_count)
        ids = np.arange(next_id, next_id + m)
        levels.append(ids)
        next_id += m
        offs = np.cumsum(lv_count) - lv_count
        cen = 0.5 * (r_lo + r_hi)
        nb_min = np.minimum.reduceat(r_lo, offs, axis=0)
        nb_max = np.maximum.reduceat(r_hi, offs, axis=0)
        cb_min = np.minimum.reduceat(cen, offs, axis=0)
        cb_max = np.maximum.reduceat(cen, offs, axis=0)
        bmin.append(nb_min)
        bmax.append(nb_max)
        parent.append(lv_parent)
        local = np.repeat(np.arange(m), lv_count)
        leaf = lv_count <= (leaf_size if cost is None else 1)
        inner = np.nonzero(~leaf)[0]
        ni = len(inner)
        node_child = np.zeros(m, dtype=np.int64)
        if ni:
            sel = ~leaf[local]
            k = (np.cumsum(~leaf) - 1)[local[sel]]     # inner rank of each reference's node
            p_lo, p_hi, p_cen, p_tri = r_lo[sel], r_hi[sel], cen[sel], r_tri[sel]
            # object split: centroids in bins
            ext = cb_max[inner] - cb_min[inner]
            safe = np.where(ext > 0, ext, 1.0)
            b = np.floor((p_cen - cb_min[inner][k]) / safe[k] * bins).astype(np.int64)
            b = np.clip(b, 0, bins - 1)
            b = np.where(ext[k] > 0, b, 0)
            best_cost = np.full(ni, INF)
            best_axis = np.zeros(ni, dtype=np.int64)
            best_split = np.zeros(ni, dtype=np.int64)
            best_overlap = np.zeros(ni)
            for ax in range(3):
                key = k * bins + b[:, ax]
                cnt = np.bincount(key, minlength=ni * bins).reshape(ni, bins)
                lo, hi = _reduce_bins(key, ni * bins, p_lo, p_hi)
                l_n = np.cumsum(cnt, axis=1)[:, :-1]
                c, j, ov = _sweep(lo.reshape(ni, bins, 3), hi.reshape(ni, bins, 3),
                                  l_n, cnt.sum(axis=1, keepdims=True) - l_n)
                better = c < best_cost
                best_cost = np.where(better, c, best_cost)
                best_axis = np.where(better, ax, best_axis)
                best_split = np.where(better, j + 1, best_split)
                best_overlap = np.where(better, ov, best_overlap)
            n_i = lv_count[inner]
            sp = None
            split_cost = best_cost
            if budget > 0:
                # spatial splits are tried where the object split's sides overlap
                # by more than a small fraction of the scene (Stich et al.'s alpha)
                if root_area is None:
                    root_area = float(_area(nb_min[0], nb_max[0]))
                # and at nodes that could not stay leaves (the others decide by the object split)
                tryit = ((best_overlap > SPATIAL_ALPHA * root_area) | ~np.isfinite(best_cost)) \
                    & (n_i > leaf_size)
                sp_cost, sp_axis, sp_plane, sp_extra = _spatial_splits(
                    tris, p_tri, p_lo, p_hi, k, ni, nb_min[inner], nb_max[inner], bins, tryit)
                use = sp_cost < best_cost
                # the budget goes to the nodes in order (the largest, nearest the root, first)
                use &= np.cumsum(np.where(use, sp_extra, 0)) <= budget
                sp = (use, sp_axis, sp_plane, sp_extra)
                split_cost = np.where(use, sp_cost, best_cost)
            if cost is not None:
                # keep as a leaf what the heuristic says costs less unsplit; no
                # valid split (all centroids in one bin) prices as no gain
                a = _area(nb_min[inner], nb_max[inner])
                split = cost[0] + cost[1] * np.where(np.isfinite(split_cost),
                                                     split_cost / np.where(a > 0, a, 1.0), n_i)
                split = np.where(a > 0, split, cost[0] + cost[1] * n_i)
                stay = (n_i <= leaf_size) & (cost[1] * n_i <= split)
                leaf[inner[stay]] = True
                go = ~stay
                rsel = go[k]
                k = (np.cumsum(go) - 1)[k[rsel]]
                p_lo, p_hi, p_tri, b = p_lo[rsel], p_hi[rsel], p_tri[rsel], b[rsel]
                best_cost, best_axis, best_split = best_cost[go], best_axis[go], best_split[go]
                if sp is not None:
                    sp = tuple(x[go] for x in sp)
                inner, n_i, ni = inner[go], n_i[go], int(go.sum())
            if sp is not None:
                budget -= int(np.sum(np.where(sp[0], sp[3], 0)))
        # this level's leaves, in node order
        lsel = leaf[local]
        leaf_ids.append(np.repeat(ids[leaf], lv_count[leaf]))
        leaf_refs.append(r_tri[lsel])
        count.append(np.where(leaf, lv_count, 0))
        child.append(node_child)
        if ni == 0:
            break
        side, r_tri, r_lo, r_hi, k = _partition(tris, p_tri, p_lo, p_hi, k, b, best_axis, best_split,
                                                best_cost, sp, n_i, ni)
        skey = k * 2 + side
        perm = np.argsort(skey, kind="stable")
        r_tri, r_lo, r_hi = r_tri[perm], r_lo[perm], r_hi[perm]
        node_child[inner] = next_id + 2 * np.arange(ni)
        lv_count = np.bincount(skey, minlength=2 * ni).astype(np.int64)
        lv_parent = np.repeat(ids[inner], 2)

    child = np.concatenate(child).astype(np.int64)
    count = np.concatenate(count).astype(np.int64)
    # leaves' references laid out depth first, left before right: a node's
    # references are one run, and the two children of a node are adjacent
    size = count.copy()
    for ids in reversed(levels):
        inn = ids[count[ids] == 0]
        size[inn] = size[child[inn]] + size[child[inn] + 1]
    start = np.zeros(len(count), dtype=np.int64)
    for ids in levels:
        inn = ids[count[ids] == 0]
        start[child[inn]] = start[inn]
        start[child[inn] + 1] = start[inn] + size[child[inn]]
    lid = np.concatenate(leaf_ids)
    refs = np.concatenate(leaf_refs)
    first = np.searchsorted(lid, lid) if len(lid) else lid   # leaf ids ascend
    order = np.empty(len(refs), dtype=np.int64)
    order[start[lid] + np.arange(len(lid)) - first] = refs
    child = np.where(count > 0, start, child)
    bvh = ClassicBVH(bmin=np.concatenate(bmin), bmax=np.concatenate(bmax), child=child,
                     count=count, parent=np.concatenate(parent).astype(np.int64))
    return bvh, order


def _spatial_splits(tris, p_tri, p_lo, p_hi, k, ni, n_lo, n_hi, bins, tryit):
    """The best spatial split of every node where tryit: (SAH sum, axis, plane,
    extra references); INF elsewhere."""
    best = np.full(ni, INF)
    best_ax = np.zeros(ni, dtype=np.int64)
    best_pl = np.zeros(ni)
    best_extra = np.zeros(ni, dtype=np.int64)
    if not tryit.any():
        return best, best_ax, best_pl, best_extra
    sel = tryit[k]
    p_tri, p_lo, p_hi, k = p_tri[sel], p_lo[sel], p_hi[sel], k[sel]
    for ax in range(3):
        base = n_lo[:, ax]
        width = (n_hi[:, ax] - base) / bins
        ok = width > 0
        wk = np.where(ok, width, 1.0)[k]
        bl = np.clip(np.floor((p_lo[:, ax] - base[k]) / wk).astype(np.int64), 0, bins - 1)
        bh = np.clip(np.floor((p_hi[:, ax] - base[k]) / wk).astype(np.int64), 0, bins - 1)
        bh = np.maximum(bh, bl)
        entry = np.bincount(k * bins + bl, minlength=ni * bins).reshape(ni, bins)
        exit_ = np.bincount(k * bins + bh, minlength=ni * bins).reshape(ni, bins)
        # every (reference, bin) it reaches: the part's box (whole for one bin)
        span = bh - bl + 1
        one = span == 1
        lo, hi = _reduce_bins(k[one] * bins + bl[one], ni * bins, p_lo[one], p_hi[one])
        multi = np.nonzero(~one)[0]
        if len(multi):
            rep = np.repeat(multi, span[multi])
            binr = bl[rep] + (np.arange(len(rep)) - np.repeat(np.cumsum(span[multi]) - span[multi],
                                                                span[multi]))
            kr = k[rep]
            a = base[kr] + binr * width[kr]
            bb = np.where(binr == bins - 1, n_hi[kr, ax], a + width[kr])
            slo, shi = _slab_boxes(tris[p_tri[rep]], p_lo[rep], p_hi[rep], np.full(len(rep), ax), a, bb)
            good = np.all(slo <= shi, axis=1)
            lo2, hi2 = _reduce_bins(kr[good] * bins + binr[good], ni * bins, slo[good], shi[good])
            lo, hi = np.minimum(lo, lo2), np.maximum(hi, hi2)
        n_left = np.cumsum(entry, axis=1)[:, :-1]
        n_right = exit_.sum(axis=1, keepdims=True) - np.cumsum(exit_, axis=1)[:, :-1]
        c, j, _ = _sweep(lo.reshape(ni, bins, 3), hi.reshape(ni, bins, 3), n_left, n_right)
        c = np.where(ok & tryit, c, INF)
        better = c < best
        best = np.where(better, c, best)
        best_ax = np.where(better, ax, best_ax)
        best_pl = np.where(better, base + (j + 1) * width, best_pl)
        extra = n_left[np.arange(ni), j] + n_right[np.arange(ni), j] - entry.sum(axis=1)
        best_extra = np.where(better, extra, best_extra)
    return best, best_ax, best_pl, best_extra


def _partition(tris, q_tri, q_lo, q_hi, k, b, ax_o, sp_o, bc_o, sp, cnt, ni):
    """Each reference's side (0 left, 1 right) in its node's split, sp = (use,
    axis, plane, extra) the nodes' spatial splits or None.  A spatial split
    repeats the references crossing its plane, one a side with its part's box;
    one that would leave a side empty falls back to the object split.  Returns
    (side, tri, lo, hi, node rank) of the next level's references."""
    nref = len(q_tri)
    side = (b[np.arange(nref), ax_o[k]] >= sp_o[k]).astype(np.int64)
    nosplit = ~np.isfinite(bc_o)
    if nosplit.any():
        # all centroids in one bin: any split is as good, halve by rank
        rank = np.arange(nref) - np.repeat(np.cumsum(cnt) - cnt, cnt)
        side = np.where(nosplit[k], (rank >= (cnt[k] // 2)).astype(np.int64), side)
    if sp is None or not sp[0].any():
        return side, q_tri, q_lo, q_hi, k
    use, sp_ax, sp_pl = sp[0].copy(), sp[1], sp[2]
    rows = np.arange(nref)
    ax, pl = sp_ax[k], sp_pl[k]
    lo_a, hi_a = q_lo[rows, ax], q_hi[rows, ax]
    on = use[k]
    c = np.nonzero(on & (lo_a < pl) & (hi_a > pl))[0]       # crossing the plane
    llo, lhi = _slab_boxes(tris[q_tri[c]], q_lo[c], q_hi[c], ax[c], lo_a[c], pl[c])
    rlo, rhi = _slab_boxes(tris[q_tri[c]], q_lo[c], q_hi[c], ax[c], pl[c], hi_a[c])
    lok = np.all(llo <= lhi, axis=1)
    rok = np.all(rlo <= rhi, axis=1)
    sp_side = (lo_a >= pl).astype(np.int64)                 # wholly one side (or on the plane)
    sp_side[c] = np.where(lok, 0, 1)
    has_l = np.bincount(k[on & (sp_side == 0)], minlength=ni) > 0
    has_r = np.bincount(np.concatenate([k[on & (sp_side == 1)], k[c[lok & rok]]]), minlength=ni) > 0
    use &= has_l & has_r
    side = np.where(use[k], sp_side, side)
    cu = use[k[c]]
    c, lok, rok = c[cu], lok[cu], rok[cu]
    llo, lhi, rlo, rhi = llo[cu], lhi[cu], rlo[cu], rhi[cu]
    lo2, hi2 = q_lo.copy(), q_hi.copy()
    lo2[c] = np.where(lok[:, None], llo, rlo)
    hi2[c] = np.where(lok[:, None], lhi, rhi)
    d = lok & rok                           # both sides: a second reference, on the right
    return (np.concatenate([side, np.ones(int(d.sum()), dtype=np.int64)]),
            np.concatenate([q_tri, q_tri[c[d]]]),
            np.concatenate([lo2, rlo[d]]), np.concatenate([hi2, rhi[d]]),
            np.concatenate([k, k[c[d]]]))


def to_two_bvh(c: ClassicBVH) -> TwoBVH:
    inner = c.count == 0
    if not inner[0]:
        # the whole scene is one leaf: a root with that leaf and an empty box
        empty_lo = np.full((1, 3), INF)
        empty_hi = np.full((1, 3), -INF)
        return TwoBVH(c.bmin[:1].copy(), c.bmax[:1].copy(), empty_lo, empty_hi,
                      c.child[:1].copy(), np.array([0]), c.count[:1].copy(), np.array([0]),
                      np.array([NULL]))
    two_index = np.cumsum(inner) - 1
    nodes = np.nonzero(inner)[0]
    L = c.child[nodes]
    R = L + 1
    l_inner = c.count[L] == 0
    r_inner = c.count[R] == 0
    par = c.parent[nodes]
    return TwoBVH(
        lmin=c.bmin[L], lmax=c.bmax[L], rmin=c.bmin[R], rmax=c.bmax[R],
        lchild=np.where(l_inner, two_index[L], c.child[L]),
        rchild=np.where(r_inner, two_index[R], c.child[R]),
        lnum=c.count[L], rnum=c.count[R],
        parent=np.where(par == NULL, NULL, two_index[np.where(par == NULL, 0, par)]),
    )


@dataclass
class QuantNodes:
    """Two-BVH nodes with their child boxes on a grid of their own (Ylitie, Karras
    and Laine 2017, for two children): per node and axis the frame's origin (the
    node's box min, a box-format value) and a step 2^e (the least power of two,
    at least the format's least normal, whose 2^bits - 1 steps span the node's box),
    and per child plane a bits-wide count of steps.  A plane decodes to origin +
    count * 2^e rounded into the box format, down for the min planes and up for the
    max planes (tni_fpc_add's RDN and RUP), and every count is chosen so that the
    decoded child box contains the child's exact one."""

    bits: int
    org: np.ndarray     # (n, 3) box-format values
    exp: np.ndarray     # (n, 3) e, as the box format's biased exponent (the step's own)
    q: np.ndarray       # (n, 12) counts: lc min xyz, lc max xyz, rc min xyz, rc max xyz


# QuantNodes.q's columns: the quantized node's count fields, in their record's order
QUANT_COUNTS = tuple(f.name for f in layout.QUANT_NODE.fields if f.kind == "q")


def _decode_planes(org, e, q, bf: Format) -> tuple[np.ndarray, np.ndarray]:
    """(min planes, max planes) of (n, 2, 3) counts q[:, :, :3], q[:, :, 3:]."""
    step = np.ldexp(1.0, e)[:, None, :]           # (n, 1, 3), exact
    o = org[:, None, :]
    return (fp.add(o, q[..., :3] * step, bf, fp.RDN), fp.add(o, q[..., 3:] * step, bf, fp.RUP))


def quantize_two(two: TwoBVH, bf: Format, bits: int) -> tuple[QuantNodes, TwoBVH]:
    """The nodes' child boxes quantized to ``bits``-bit counts (QuantNodes), and the
    two-BVH with the decoded boxes, the ones the box test then uses."""
    if bf.exp_w > 8:
        raise ValueError(f"box_quant: the {bf.name} box format's exponent does not fit the 8-bit step field")
    top = (1 << bits) - 1
    cmin = np.stack([two.lmin, two.rmin], axis=1)      # (n, 2, 3)
    cmax = np.stack([two.lmax, two.rmax], axis=1)
    org, hi = cmin.min(axis=1), cmax.max(axis=1)
    if not (np.all(np.isfinite(org)) and np.all(np.isfinite(hi))):
        raise ValueError(f"box_quant: a node's box reaches beyond the {bf.name} format's range")
    ext = hi - org
    e = np.where(ext > 0, np.ceil(np.log2(np.where(ext > 0, ext, 1.0) / top)), bf.emin).astype(np.int64)
    e = np.maximum(e, bf.emin)
    e = np.where((e > bf.emin) & (top * np.ldexp(1.0, e - 1) >= ext), e - 1, e)
    e = np.where(top * np.ldexp(1.0, e) < ext, e + 1, e)
    for _ in range(64):      # a count that does not reach its plane widens the axis's step
        step = np.ldexp(1.0, e)[:, None, :]
        qlo = np.clip(np.floor((cmin - org[:, None, :]) / step), 0, top)
        qhi = np.clip(np.ceil((cmax - org[:, None, :]) / step), 0, top)
        for _ in range(8):   # the subtraction above may round: step the counts outward
            lo, hi_d = _decode_planes(org, e, np.concatenate([qlo, qhi], axis=2), bf)
            bad_lo, bad_hi = (lo > cmin) & (qlo > 0), (hi_d < cmax) & (qhi < top)
            if not (bad_lo.any() or bad_hi.any()):
                break
            qlo, qhi = qlo - bad_lo, qhi + bad_hi
        short = np.any((hi_d < cmax) | (lo > cmin), axis=1)   # (n, 3)
        if not short.any():
            break
        e = e + short
    else:
        raise ValueError("box_quant: no step holds a node's child boxes")
    if np.any(e + bits - 1 > bf.emax):
        raise ValueError(f"box_quant: a node's steps overflow the {bf.name} format")
    q = np.concatenate([qlo, qhi], axis=2).astype(np.int64)   # (n, 2, 6)
    quant = QuantNodes(bits, org, e + bf.bias, q.reshape(len(q), 12))
    dec = TwoBVH(lo[:, 0], hi_d[:, 0], lo[:, 1], hi_d[:, 1], two.lchild, two.rchild, two.lnum,
                 two.rnum, two.parent)
    return quant, dec


def decode_quant(quant: QuantNodes, bf: Format) -> tuple[np.ndarray, ...]:
    """(lmin, lmax, rmin, rmax) of quantized nodes: what the TRV's decoder computes."""
    lo, hi = _decode_planes(quant.org, quant.exp - bf.bias, quant.q.reshape(-1, 2, 6), bf)
    return lo[:, 0], hi[:, 0], lo[:, 1], hi[:, 1]


def check_packed(two: TwoBVH, n_tris: int, max_prim_id: int):
    """A packed two-BVH node's fields hold the scene (model/layout.py TWO_NODE pbits)."""
    top = (1 << layout.PACKED_INDEX_BITS) - 1      # all ones: NULL
    count = (1 << layout.PACKED_COUNT_BITS) - 1
    big = max(int(two.lnum.max(initial=0)), int(two.rnum.max(initial=0)))
    if two.n >= top or n_tris > top or max_prim_id >= top:
        raise ValueError(f"storage packed: {two.n:,} two-BVH nodes, {n_tris:,} triangles, "
                         f"primitive ids up to {max_prim_id:,}; its {layout.PACKED_INDEX_BITS}-bit "
                         f"indices hold at most {top - 1:,}")
    if big > count:
        raise ValueError(f"storage packed: a leaf of {big} triangles; its "
                         f"{layout.PACKED_COUNT_BITS}-bit counts hold at most {count} (leaf_size)")


def _build_cached(q, build: Build, bins: int, cost, cache):
    """build_classic, kept in the folder cache (a Path or None) for builds with
    spatial splits (tens of seconds on a large scene): keyed by the triangles'
    bytes, the options and this module's source, so a changed builder rebuilds."""
    if cache is None or not build.spatial:
        return build_classic(q, build.leaf_size, bins, cost, build.spatial)
    import hashlib
    h = hashlib.sha1(np.ascontiguousarray(q).tobytes())
    h.update(repr((build.leaf_size, bins, cost, build.spatial)).encode())
    h.update(open(__file__, "rb").read())
    path = Path(cache) / f"bvh-{h.hexdigest()[:20]}.npz"
    if path.exists():
        d = np.load(path)
        return ClassicBVH(d["bmin"], d["bmax"], d["child"], d["count"], d["parent"]), d["order"]
    c, order = build_classic(q, build.leaf_size, bins, cost, build.spatial)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp.npz")
    np.savez(tmp, bmin=c.bmin, bmax=c.bmax, child=c.child, count=c.count, parent=c.parent, order=order)
    tmp.replace(path)
    return c, order


def build_scene(tris: np.ndarray, fmt: Format = FP32, leaf_size: "int | Build" = 4, bins: int = 16,
                prim_id: np.ndarray | None = None, box_fmt: Format | None = None,
                storage: str = "full", box_quant: int = 0, cache=None) -> Scene:
    """Quantise the vertices to fmt, build both hierarchies, reorder triangles; the
    node boxes round outward into box_fmt (fmt when None); box_quant k > 0 puts
    the two-BVH's child boxes on k-bit grids of their nodes (quantize_two);
    storage lays out the memory image (it changes no value); leaf_size is a leaf
    size or a Build (every option of the scene file's [bvh] table); cache, a
    folder, keeps builds with spatial splits (_build_cached)."""
    build = leaf_size if isinstance(leaf_size, Build) else Build(leaf_size=leaf_size)
    layout.check_storage(storage)
    if (storage == "quantized") != (box_quant > 0):
        raise ValueError("storage quantized and box_quant > 0 go together "
                         f"(storage {storage}, box_quant {box_quant})")
    tris = np.asarray(tris, dtype=np.float64)
    q = fp.quantize(tris, fmt)
    if not np.all(np.isfinite(q)):
        raise ValueError(f"vertices overflow the {fmt.name} format")
    pid = np.arange(len(tris)) if prim_id is None else np.asarray(prim_id)
    n_in = len(q)
    dropped = 0
    if build.drop_degenerate:
        keep = ~degenerate(q)
        dropped = int(n_in - keep.sum())
        if not keep.any():
            raise ValueError("every triangle has zero area")
        q, pid = q[keep], pid[keep]
    cost = None if build.pass_cost is None else (build.pass_cost, 1.0)
    classic, order = _build_cached(q, build, bins, cost, cache)
    # boxes were computed from triangle-format values, so they are exact in that
    # format; round outward into the box format, the rule any reduced-precision box
    # must follow (ROBUSTNESS B11), so every box still contains its triangles
    bf = fmt if box_fmt is None else box_fmt
    classic.bmin = fp.quantize(classic.bmin, bf, fp.RDN)
    classic.bmax = fp.quantize(classic.bmax, bf, fp.RUP)
    two = to_two_bvh(classic)
    quant = None
    if box_quant:
        quant, two = quantize_two(two, bf, box_quant)
    if storage != "full":
        check_packed(two, len(order), int(pid.max(initial=0)))
    return Scene(fmt, q[order], pid[order], classic, two, build.leaf_size,
                 None if bf == fmt else bf, storage, quant, build, dropped, n_in)


def scene_for(tris: np.ndarray, num, leaf_size: "int | Build" = 4, **kw) -> Scene:
    """build_scene with the formats and box quantization of Numerics ``num`` (its
    quantized nodes stored quantized, otherwise full unless storage is given)."""
    storage = kw.pop("storage", "full")
    storage = "quantized" if num.box_quant else storage
    return build_scene(tris, num.fmt, leaf_size, box_fmt=num.box_fmt, storage=storage,
                       box_quant=num.box_quant, **kw)


# ------------------------------------------------------------------ memory image

def _field_fmt(f: layout.Field, fmt: Format, box_fmt: Format | None) -> Format | None:
    """The format of a float field (None: an integer field)."""
    if f.kind == "f":
        return fmt
    if f.kind == "b":
        return fmt if box_fmt is None else box_fmt
    return None


def _float_width(rec: layout.Record, fmt: Format, box_fmt: Format | None) -> int:
    """The width of the record's float fields: one format in a record with a packed
    form (the others are full in every storage, which ignores the width)."""
    kinds = {f.kind for f in rec.fields} & {"f", "b"}
    if len(kinds) != 1:
        return 32
    return _field_fmt(layout.Field("", 0, kind=kinds.pop()), fmt, box_fmt).width


def record_words(rec: layout.Record, storage: str, fmt: Format,
                 box_fmt: Format | None = None, qk: int = 0) -> int:
    """32-bit words of one record in a storage."""
    return layout.record_bits(rec, storage, _float_width(rec, fmt, box_fmt), qk) // 32


def _put(words: np.ndarray, rec: layout.Record, name: str, values, fmt: Format,
         box_fmt: Format | None, storage: str, qk: int):
    f = rec.field(name)
    place = layout.placement(rec, name, storage, _float_width(rec, fmt, box_fmt), qk)
    if place is None:
        return
    pos, width = place
    v = np.asarray(values)
    ff = _field_fmt(f, fmt, box_fmt)
    bits = fp.encode(v, ff).astype(np.uint64) if ff else (v.astype(np.int64) & 0xFFFF_FFFF).astype(np.uint64)
    mask = np.uint64((1 << width) - 1)
    if f.null and width < 32:
        bits = np.where(bits == NULL, mask, bits)
    elif np.any(bits > mask):
        raise ValueError(f"{rec.name}.{name}: value does not fit {width} bits")
    w, s = divmod(pos, 32)
    bits = (bits & mask) << np.uint64(s)          # at most 32 + 31 bits
    words[:, w] |= bits & np.uint64(0xFFFF_FFFF)
    if s + width > 32:
        words[:, w + 1] |= bits >> np.uint64(32)


def _get(words: np.ndarray, rec: layout.Record, name: str, fmt: Format,
         box_fmt: Format | None, storage: str, qk: int):
    f = rec.field(name)
    pos, width = layout.placement(rec, name, storage, _float_width(rec, fmt, box_fmt), qk)
    w, s = divmod(pos, 32)
    both = words[:, w].astype(np.uint64)
    if s + width > 32:
        both |= words[:, w + 1].astype(np.uint64) << np.uint64(32)
    mask = np.uint64((1 << width) - 1)
    bits = (both >> np.uint64(s)) & mask
    ff = _field_fmt(f, fmt, box_fmt)
    if ff:
        return fp.decode(bits, ff)
    if f.null and width < 32:
        bits = np.where(bits == mask, np.uint64(NULL), bits)
    return bits.astype(np.int64)


def encode_records(rec: layout.Record, n: int, fields: dict, fmt: Format,
                   box_fmt: Format | None = None, storage: str = "full", qk: int = 0) -> np.ndarray:
    """Records of ``rec`` from field arrays: kind "f" fields in ``fmt``, kind "b" in
    ``box_fmt`` (``fmt`` when None), laid out in ``storage`` (qk: counts' bits)."""
    words = np.zeros((n, record_words(rec, storage, fmt, box_fmt, qk)), dtype=np.uint64)
    for name, vals in fields.items():
        _put(words, rec, name, vals, fmt, box_fmt, storage, qk)
    return words.astype(np.uint32)


def decode_records(rec: layout.Record, words: np.ndarray, fmt: Format,
                   box_fmt: Format | None = None, storage: str = "full", qk: int = 0) -> dict:
    words = np.asarray(words, dtype=np.uint32).reshape(-1, record_words(rec, storage, fmt, box_fmt, qk))
    return {f.name: _get(words, rec, f.name, fmt, box_fmt, storage, qk) for f in rec.fields
            if layout.placement(rec, f.name, storage, _float_width(rec, fmt, box_fmt), qk)
            and not f.name.startswith("rsvd")}


def _box_fields(prefix: str, lo: np.ndarray, hi: np.ndarray) -> dict:
    d = {}
    for i, c in enumerate("xyz"):
        d[f"{prefix}_min_{c}"] = lo[:, i]
        d[f"{prefix}_max_{c}"] = hi[:, i]
    return d


@dataclass
class MemoryImage:
    words: np.ndarray  # uint32, the whole image
    two_base: int      # byte addresses of the regions (classic: of node 0,
    classic_base: int  # layout.CLASSIC_OFFSET into its region)
    tri_base: int
    storage: str = "full"
    rec_words: dict = field(default_factory=dict)   # record name -> words, where not rec.words
    box_quant: int = 0                              # quantized nodes' count bits

    def words_of(self, rec: layout.Record) -> int:
        return self.rec_words.get(rec.name, rec.words)

    def region(self, base: int, rec: layout.Record, n: int) -> np.ndarray:
        w0 = base // 4
        return self.words[w0:w0 + n * self.words_of(rec)]


def _align(nbytes: int) -> int:
    a = layout.REGION_ALIGN
    return (nbytes + a - 1) // a * a


def node_bytes(s: Scene, arch: str = "two") -> int:
    """Bytes of one node record of the architecture in the scene's storage."""
    if arch != "two":
        return layout.CLASSIC_NODE.bytes
    return layout.record_bytes(layout.node_record(s.storage), s.storage, s.bfmt.width, s.box_quant)


def scene_bytes(s: Scene, arch: str = "two") -> dict:
    """Bytes of the scene the unit reads in its storage: the architecture's nodes and
    the triangles (records only, before region alignment)."""
    n = s.two.n if arch == "two" else s.classic.n
    return {"nodes": n * node_bytes(s, arch),
            "triangles": len(s.tris) * layout.record_bytes(layout.TRIANGLE, s.storage, s.fmt.width)}


def memory_image(s: Scene) -> MemoryImage:
    fmt, bf = s.fmt, s.bfmt
    t = s.two
    links = {"lchild": t.lchild, "rchild": t.rchild, "lprims_num": t.lnum, "rprims_num": t.rnum,
             "parent": t.parent}
    if s.quant is None:
        two = encode_records(layout.TWO_NODE, t.n, {
            **_box_fields("lc", t.lmin, t.lmax), **_box_fields("rc", t.rmin, t.rmax), **links},
            fmt, bf, s.storage)
    else:
        qn = s.quant
        two = encode_records(layout.QUANT_NODE, t.n, {
            **{f"org_{a}": qn.org[:, i] for i, a in enumerate("xyz")},
            **{f"exp_{a}": qn.exp[:, i] for i, a in enumerate("xyz")},
            **{n: qn.q[:, i] for i, n in enumerate(QUANT_COUNTS)}, **links}, fmt, bf, s.storage, qn.bits)
    c = s.classic
    cpar = np.where(c.parent == NULL, (1 << 24) - 1, c.parent)
    cla = encode_records(layout.CLASSIC_NODE, c.n, {
        **_box_fields("box", c.bmin, c.bmax), "child": c.child, "count": c.count,
        "parent": cpar}, fmt, bf)
    tf = {f"v{v}_{ch}": s.tris[:, v, i] for v in range(3) for i, ch in enumerate("xyz")}
    tf["prim_id"] = s.prim_id
    tri = encode_records(layout.TRIANGLE, len(s.tris), tf, fmt, storage=s.storage)
    two_base = 0
    classic_base = _align(two.nbytes) + layout.CLASSIC_OFFSET
    tri_base = _align(classic_base + cla.nbytes)
    total = tri_base + _align(tri.nbytes)
    words = np.zeros(total // 4, dtype=np.uint32)
    words[two_base // 4: two_base // 4 + two.size] = two.ravel()
    words[classic_base // 4: classic_base // 4 + cla.size] = cla.ravel()
    words[tri_base // 4: tri_base // 4 + tri.size] = tri.ravel()
    return MemoryImage(words, two_base, classic_base, tri_base, s.storage,
                       {layout.TWO_NODE.name: two.shape[1], layout.TRIANGLE.name: tri.shape[1]},
                       s.box_quant)


def decode_image(img: MemoryImage, n_two: int, n_classic: int, n_tri: int, fmt: Format,
                 box_fmt: Format | None = None):
    """Decode the three regions back into (TwoBVH, ClassicBVH, tris, prim_id); a
    quantized node's boxes decoded as the TRV does (decode_quant)."""
    node = layout.node_record(img.storage)
    d = decode_records(node, img.region(img.two_base, layout.TWO_NODE, n_two), fmt,
                       box_fmt, img.storage, img.box_quant)

    def box(prefix, d):
        lo = np.stack([d[f"{prefix}_min_{c}"] for c in "xyz"], axis=1)
        hi = np.stack([d[f"{prefix}_max_{c}"] for c in "xyz"], axis=1)
        return lo, hi

    if img.box_quant:
        qn = QuantNodes(img.box_quant, np.stack([d[f"org_{a}"] for a in "xyz"], axis=1),
                        np.stack([d[f"exp_{a}"] for a in "xyz"], axis=1),
                        np.stack([d[n] for n in QUANT_COUNTS], axis=1))
        lmin, lmax, rmin, rmax = decode_quant(qn, box_fmt or fmt)
    else:
        lmin, lmax = box("lc", d)
        rmin, rmax = box("rc", d)
    two = TwoBVH(lmin, lmax, rmin, rmax, d["lchild"], d["rchild"], d["lprims_num"],
                 d["rprims_num"], d["parent"])
    d = decode_records(layout.CLASSIC_NODE,
                       img.region(img.classic_base, layout.CLASSIC_NODE, n_classic), fmt,
                       box_fmt)
    bmin, bmax = box("box", d)
    par = np.where(d["parent"] == (1 << 24) - 1, NULL, d["parent"])
    classic = ClassicBVH(bmin, bmax, d["child"], d["count"], par)
    d = decode_records(layout.TRIANGLE, img.region(img.tri_base, layout.TRIANGLE, n_tri), fmt,
                       storage=img.storage)
    tris = np.stack([np.stack([d[f"v{v}_{c}"] for c in "xyz"], axis=1) for v in range(3)], axis=1)
    return two, classic, tris, d["prim_id"]
