# SPDX-License-Identifier: MIT
"""Binned-SAH BVH build, the two-BVH and classic layouts, and the memory image.

The build is breadth first and vectorised over all nodes of a level, so a 200K
triangle scene builds in seconds.  Node numbering is breadth first, which puts the
two children of every node next to each other (classic layout: right = left + 1)
and keeps sibling leaves' primitives contiguous (two-BVH merged leaf lists).
"""
from __future__ import annotations

from dataclasses import dataclass, field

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


def build_classic(tris: np.ndarray, leaf_size: int = 4, bins: int = 16):
    """Binned SAH build.  Returns (ClassicBVH, order) with order the triangle permutation."""
    if leaf_size < 1 or leaf_size > 255:
        raise ValueError(f"leaf_size={leaf_size}: must be in 1..255")
    n = len(tris)
    if n == 0:
        raise ValueError("no triangles")
    pmin = tris.min(axis=1)
    pmax = tris.max(axis=1)
    cen = 0.5 * (pmin + pmax)
    order = np.arange(n, dtype=np.int64)

    bmin, bmax, child, count, parent = [], [], [], [], []
    # level state: new nodes with their segment of `order`
    lv_start = np.array([0])
    lv_count = np.array([n])
    lv_parent = np.array([NULL], dtype=np.int64)
    next_id = 0
    while len(lv_start):
        m = len(lv_start)
        ids = np.arange(next_id, next_id + m)
        next_id += m
        idx = _segments(lv_start, lv_count)
        prims = order[idx]
        offs = np.cumsum(lv_count) - lv_count
        nb_min = np.minimum.reduceat(pmin[prims], offs, axis=0)
        nb_max = np.maximum.reduceat(pmax[prims], offs, axis=0)
        cb_min = np.minimum.reduceat(cen[prims], offs, axis=0)
        cb_max = np.maximum.reduceat(cen[prims], offs, axis=0)
        bmin.append(nb_min)
        bmax.append(nb_max)
        parent.append(lv_parent)
        leaf = lv_count <= leaf_size
        node_child = np.where(leaf, lv_start, 0)
        node_count = np.where(leaf, lv_count, 0)

        inner = np.nonzero(~leaf)[0]
        if len(inner) == 0:
            child.append(node_child)
            count.append(node_count)
            break
        # primitives of inner nodes
        sel = np.repeat(~leaf, lv_count)
        p_idx = idx[sel]
        p = prims[sel]
        local = np.repeat(np.arange(m), lv_count)[sel]
        ilocal = np.cumsum(~leaf) - 1  # node -> inner rank
        k = ilocal[local]
        ni = len(inner)
        ext = cb_max[inner] - cb_min[inner]
        safe = np.where(ext > 0, ext, 1.0)
        b = np.floor((cen[p] - cb_min[inner][k]) / safe[k] * bins).astype(np.int64)
        b = np.clip(b, 0, bins - 1)
        b = np.where(ext[k] > 0, b, 0)
        best_cost = np.full(ni, INF)
        best_axis = np.zeros(ni, dtype=np.int64)
        best_split = np.zeros(ni, dtype=np.int64)
        for ax in range(3):
            key = k * bins + b[:, ax]
            cnt = np.bincount(key, minlength=ni * bins).reshape(ni, bins)
            lo = np.full((ni * bins, 3), INF)
            hi = np.full((ni * bins, 3), -INF)
            np.minimum.at(lo, key, pmin[p])
            np.maximum.at(hi, key, pmax[p])
            lo = lo.reshape(ni, bins, 3)
            hi = hi.reshape(ni, bins, 3)
            l_lo = np.minimum.accumulate(lo, axis=1)[:, :-1]
            l_hi = np.maximum.accumulate(hi, axis=1)[:, :-1]
            r_lo = np.minimum.accumulate(lo[:, ::-1], axis=1)[:, ::-1][:, 1:]
            r_hi = np.maximum.accumulate(hi[:, ::-1], axis=1)[:, ::-1][:, 1:]
            l_n = np.cumsum(cnt, axis=1)[:, :-1]
            r_n = cnt.sum(axis=1, keepdims=True) - l_n
            cost = _area(l_lo, l_hi) * l_n + _area(r_lo, r_hi) * r_n
            cost = np.where((l_n > 0) & (r_n > 0), cost, INF)
            j = np.argmin(cost, axis=1)
            c = cost[np.arange(ni), j]
            better = c < best_cost
            best_cost = np.where(better, c, best_cost)
            best_axis = np.where(better, ax, best_axis)
            best_split = np.where(better, j + 1, best_split)
        # side per primitive: 0 left, 1 right; no valid split -> split by rank
        go_right = b[np.arange(len(p)), best_axis[k]] >= best_split[k]
        nosplit = ~np.isfinite(best_cost)
        if nosplit.any():
            # all centroids coincide: any split is as good, halve by rank
            cnt_i = lv_count[inner]
            rank = np.arange(len(p)) - np.repeat(np.cumsum(cnt_i) - cnt_i, cnt_i)
            ns = nosplit[k]
            go_right = np.where(ns, rank >= (cnt_i[k] // 2), go_right)
        skey = k * 2 + go_right.astype(np.int64)
        perm = np.argsort(skey, kind="stable")
        order[p_idx] = p[perm]
        n_left = np.bincount(k, weights=~go_right, minlength=ni).astype(np.int64)
        st = lv_start[inner]
        ct = lv_count[inner]
        new_start = np.stack([st, st + n_left], axis=1).ravel()
        new_count = np.stack([n_left, ct - n_left], axis=1).ravel()
        new_parent = np.repeat(ids[inner], 2)
        first_child = next_id + 2 * np.arange(ni)
        node_child[inner] = first_child
        child.append(node_child)
        count.append(node_count)
        lv_start, lv_count, lv_parent = new_start, new_count, new_parent

    bvh = ClassicBVH(
        bmin=np.concatenate(bmin), bmax=np.concatenate(bmax),
        child=np.concatenate(child).astype(np.int64),
        count=np.concatenate(count).astype(np.int64),
        parent=np.concatenate(parent).astype(np.int64),
    )
    return bvh, order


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


def build_scene(tris: np.ndarray, fmt: Format = FP32, leaf_size: int = 4, bins: int = 16,
                prim_id: np.ndarray | None = None, box_fmt: Format | None = None,
                storage: str = "full", box_quant: int = 0) -> Scene:
    """Quantise the vertices to fmt, build both hierarchies, reorder triangles; the
    node boxes round outward into box_fmt (fmt when None); box_quant k > 0 puts
    the two-BVH's child boxes on k-bit grids of their nodes (quantize_two);
    storage lays out the memory image (it changes no value)."""
    layout.check_storage(storage)
    if (storage == "quantized") != (box_quant > 0):
        raise ValueError("storage quantized and box_quant > 0 go together "
                         f"(storage {storage}, box_quant {box_quant})")
    tris = np.asarray(tris, dtype=np.float64)
    q = fp.quantize(tris, fmt)
    if not np.all(np.isfinite(q)):
        raise ValueError(f"vertices overflow the {fmt.name} format")
    classic, order = build_classic(q, leaf_size, bins)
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
    pid = np.arange(len(tris)) if prim_id is None else np.asarray(prim_id)
    if storage != "full":
        check_packed(two, len(tris), int(pid.max(initial=0)))
    return Scene(fmt, q[order], pid[order], classic, two, leaf_size,
                 None if bf == fmt else bf, storage, quant)


def scene_for(tris: np.ndarray, num, leaf_size: int = 4, **kw) -> Scene:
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
