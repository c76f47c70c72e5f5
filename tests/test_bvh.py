# SPDX-License-Identifier: MIT
"""BVH build invariants, the two-BVH conversion, memory image round trips, layout."""
from __future__ import annotations

import numpy as np
import pytest

from model import bvh, layout
from model.fp import FP32, Format
from model.layout import NULL

from .conftest import SEED


def scene_of(n, seed=SEED, leaf_size=4, fmt=FP32):
    rng = np.random.default_rng(seed)
    c = rng.uniform(-5, 5, (n, 1, 3))
    return bvh.build_scene(c + rng.normal(0, 0.3, (n, 3, 3)), fmt, leaf_size)


@pytest.mark.parametrize("leaf_size", [1, 2, 4, 8])
def test_classic_invariants(leaf_size):
    s = scene_of(3000, leaf_size=leaf_size)
    c = s.classic
    inner = np.nonzero(c.count == 0)[0]
    leaf = np.nonzero(c.count > 0)[0]
    L = c.child[inner]
    # siblings adjacent, children inside parents, parents point back
    for ch in (L, L + 1):
        assert np.all(c.parent[ch] == inner)
        assert np.all(c.bmin[ch] >= c.bmin[inner]) and np.all(c.bmax[ch] <= c.bmax[inner])
    assert c.parent[0] == NULL
    # left children at odd indices: the single-pipeline TRV finds a node's left
    # sibling as (node - 1) | 1 when it backtracks
    assert np.all(L % 2 == 1)
    # every primitive in exactly one leaf, leaf sizes respected
    assert np.all(c.count[leaf] <= leaf_size)
    covered = np.zeros(len(s.tris), dtype=int)
    for f, n in zip(c.child[leaf], c.count[leaf]):
        covered[f:f + n] += 1
    assert np.all(covered == 1)
    # leaf boxes contain their triangles
    for i in leaf[:500]:
        tri = s.tris[c.child[i]:c.child[i] + c.count[i]]
        assert np.all(tri.min(axis=(0, 1)) >= c.bmin[i]) and np.all(tri.max(axis=(0, 1)) <= c.bmax[i])
    assert sorted(s.prim_id.tolist()) == list(range(len(s.tris)))


def test_two_bvh_matches_classic_and_merged_leaves_are_contiguous():
    s = scene_of(2000)
    c, t = s.classic, s.two
    assert t.n == np.count_nonzero(c.count == 0)
    both = (t.lnum > 0) & (t.rnum > 0)
    assert both.any()
    assert np.all(t.rchild[both] == t.lchild[both] + t.lnum[both])
    # parent pointers: the node that points to an inner child is its parent
    for side_child, side_num in ((t.lchild, t.lnum), (t.rchild, t.rnum)):
        inner = np.nonzero(side_num == 0)[0]
        assert np.all(t.parent[side_child[inner]] == inner)
    assert t.parent[0] == NULL
    # one level fewer: the original root is not stored
    assert np.array_equal(t.lmin[0], c.bmin[1]) and np.array_equal(t.rmax[0], c.bmax[2])


def test_single_leaf_scene():
    s = scene_of(3, leaf_size=4)
    assert s.classic.n == 1 and s.two.n == 1
    assert s.two.lnum[0] == 3 and s.two.rnum[0] == 0
    assert np.all(np.isinf(s.two.rmin)) and np.all(s.two.rmin > s.two.rmax)


@pytest.mark.parametrize("fmt", [FP32, Format(8, 15), Format(5, 10)], ids=lambda f: f.name)
def test_memory_image_round_trip(fmt):
    rng = np.random.default_rng(SEED)
    c = rng.uniform(-5, 5, (1500, 1, 3))
    s = bvh.build_scene(c + rng.normal(0, 0.3, (1500, 3, 3)), fmt, 4)
    img = bvh.memory_image(s)
    for base in (img.two_base, img.classic_base - layout.CLASSIC_OFFSET, img.tri_base):
        assert base % layout.REGION_ALIGN == 0
    # every sibling pair of the classic BVH in one 64-byte line
    inner = s.classic.count == 0
    left = img.classic_base + s.classic.child[inner] * layout.CLASSIC_NODE.bytes
    assert np.all(left // 64 == (left + layout.CLASSIC_NODE.bytes) // 64)
    assert img.tri_base >= img.classic_base + s.classic.n * layout.CLASSIC_NODE.bytes
    two, cl, tris, pid = bvh.decode_image(img, s.two.n, s.classic.n, len(s.tris), fmt)
    for f in ("lmin", "lmax", "rmin", "rmax", "lchild", "rchild", "lnum", "rnum", "parent"):
        assert np.array_equal(getattr(two, f), getattr(s.two, f)), f
    for f in ("bmin", "bmax", "child", "count", "parent"):
        assert np.array_equal(getattr(cl, f), getattr(s.classic, f)), f
    assert np.array_equal(tris, s.tris) and np.array_equal(pid, s.prim_id)
    # every word above a float's width is zero
    if fmt.width < 32:
        words = img.region(img.tri_base, layout.TRIANGLE, len(s.tris)).reshape(-1, 12)
        assert np.all(words[:, :9] >> fmt.width == 0)


def test_record_sizes_match_design():
    assert layout.TWO_NODE.bytes == 64
    assert layout.CLASSIC_NODE.bytes == 32
    for r in layout.RECORDS:
        seen = {}
        for f in r.fields:
            assert 0 <= f.word < r.words and f.lsb + f.width <= 32
            bits = set(range(f.lsb, f.lsb + f.width))
            assert not (seen.get(f.word, set()) & bits), f"{r.name}.{f.name} overlaps"
            seen.setdefault(f.word, set()).update(bits)


def test_verilog_layout_header_is_current():
    assert layout.HEADER_PATH.exists(), "run `make layout`"
    assert layout.HEADER_PATH.read_text() == layout.verilog_header(), \
        "rtl/include/tni_layout.vh is stale: run `make layout`"
    assert layout.UNPACK_PATH.read_text() == layout.verilog_unpack_header(), \
        "rtl/include/tni_layout_unpack.vh is stale: run `make layout`"
    assert layout.DOC_PATH.read_text() == layout.markdown_doc(), "docs/layout.md is stale: run `make layout`"


def test_boxes_round_outward_in_reduced_formats():
    rng = np.random.default_rng(SEED)
    tris = rng.uniform(-3, 3, (500, 3, 3))
    s = bvh.build_scene(tris, Format(5, 10), 2)
    c = s.classic
    leaf = np.nonzero(c.count > 0)[0]
    for i in leaf:
        tri = s.tris[c.child[i]:c.child[i] + c.count[i]]
        assert np.all(tri.min(axis=(0, 1)) >= c.bmin[i]) and np.all(tri.max(axis=(0, 1)) <= c.bmax[i])


def test_build_is_deterministic():
    a = scene_of(4000)
    b = scene_of(4000)
    assert np.array_equal(a.tris, b.tris) and np.array_equal(a.classic.child, b.classic.child)


def test_sah_beats_median_quality():
    """SAH cost of the build is below that of a naive split-in-half-by-index tree."""
    s = scene_of(4000)
    c = s.classic

    def area(lo, hi):
        e = hi - lo
        return e[:, 0] * e[:, 1] + e[:, 1] * e[:, 2] + e[:, 2] * e[:, 0]

    inner = c.count == 0
    cost = area(c.bmin[inner], c.bmax[inner]).sum() + (area(c.bmin[~inner], c.bmax[~inner]) * c.count[~inner]).sum()
    # reference: a tree over the triangles in random order, built by halving
    rng = np.random.default_rng(SEED)
    tris = s.tris[rng.permutation(len(s.tris))]
    ref = 0.0
    stack = [(0, len(tris))]
    while stack:
        lo, hi = stack.pop()
        b = tris[lo:hi].reshape(-1, 3)
        a = area(b.min(0)[None], b.max(0)[None])[0]
        if hi - lo <= 4:
            ref += a * (hi - lo)
        else:
            ref += a
            mid = (lo + hi) // 2
            stack += [(lo, mid), (mid, hi)]
    assert cost < 0.2 * ref


@pytest.mark.parametrize("fw", range(8, 33))
@pytest.mark.parametrize("qk", [2, 6, 8, 10, 16])
def test_packed_fields_fit_their_record_without_overlap(fw, qk):
    for r in layout.PACKED_RECORDS:
        bits, used = layout.record_bits(r, "packed", fw, qk), set()
        assert bits & (bits - 1) == 0 and bits <= 32 * r.words
        for f in r.fields:
            place = layout.placement(r, f.name, "packed", fw, qk)
            if place is None:
                assert f.pbits == 0
                continue
            span = set(range(place[0], sum(place)))
            assert not span & used and max(span) < bits, f"{r.name}.{f.name} at fw={fw}"
            used |= span
        assert max(used) >= bits // 2, f"{r.name} at fw={fw}: a smaller record would do"


@pytest.mark.parametrize("fmt, box, node_b, tri_b", [
    (FP32, None, 64, 64), (Format(8, 15), Format(5, 10), 32, 32), (FP32, Format(5, 10), 32, 64),
    (Format(5, 10), Format(8, 15), 64, 32)])
def test_packed_image_holds_the_same_scene(fmt, box, node_b, tri_b):
    """A packed memory image decodes to the scene it was written from, with the record
    sizes docs/layout.md gives; the full one is unchanged."""
    tris = np.random.default_rng(SEED).uniform(-3, 3, (300, 3, 3))
    s = bvh.build_scene(tris, fmt, box_fmt=box, storage="packed")
    img = bvh.memory_image(s)
    assert 4 * img.words_of(layout.TWO_NODE) == node_b and 4 * img.words_of(layout.TRIANGLE) == tri_b
    two, classic, t, pid = bvh.decode_image(img, s.two.n, s.classic.n, len(s.tris), s.fmt, s.box_fmt)
    for a in ("lmin", "lmax", "rmin", "rmax", "lchild", "rchild", "lnum", "rnum", "parent"):
        assert np.array_equal(getattr(two, a), getattr(s.two, a)), a
    assert np.array_equal(t, s.tris) and np.array_equal(pid, s.prim_id)
    assert two.parent[0] == layout.NULL
    full = bvh.memory_image(bvh.build_scene(tris, fmt, box_fmt=box))
    assert len(img.words) <= len(full.words) and full.storage == "full"


def test_packed_storage_refuses_what_its_fields_cannot_hold():
    tris = np.random.default_rng(SEED).uniform(-3, 3, (64, 3, 3))
    with pytest.raises(ValueError, match="leaf of 8 triangles; its 3-bit counts hold at most 7"):
        bvh.build_scene(np.repeat(tris[:1], 8, axis=0), storage="packed", leaf_size=8)
    with pytest.raises(ValueError, match="storage 'tight': expected one of full, packed"):
        bvh.build_scene(tris, storage="tight")


# ------------------------------------------------------------------ build options

def slivers(n, seed=SEED):
    """Long thin triangles at random orientations: what spatial splits are for."""
    rng = np.random.default_rng(seed)
    a = rng.uniform(-5, 5, (n, 3))
    d = rng.normal(0, 1, (n, 3))
    d *= rng.uniform(2, 8, (n, 1)) / np.linalg.norm(d, axis=1, keepdims=True)
    w = rng.normal(0, 0.05, (n, 3))
    return np.stack([a, a + d, a + w], axis=1)


def leaf_of_reference(c):
    """The leaf that holds each reference (position in the scene's triangle list)."""
    leaf = np.nonzero(c.count > 0)[0]
    owner = np.full(int(c.count[leaf].sum()), -1)
    for i in leaf:
        owner[c.child[i]:c.child[i] + c.count[i]] = i
    return owner


def test_spatial_splits_cover_every_triangle():
    tris = slivers(1500)
    s = bvh.build_scene(tris, FP32, bvh.Build(spatial=0.5))
    c = s.classic
    assert s.triangles == 1500 and 1500 < len(s.tris) <= 1500 + 750
    assert sorted(set(s.prim_id.tolist())) == list(range(1500))   # every triangle referenced
    owner = leaf_of_reference(c)
    assert np.all(owner >= 0)
    # children inside their parents, siblings adjacent, as for any build
    inner = np.nonzero(c.count == 0)[0]
    for ch in (c.child[inner], c.child[inner] + 1):
        assert np.all(c.parent[ch] == inner)
        assert np.all(c.bmin[ch] >= c.bmin[inner]) and np.all(c.bmax[ch] <= c.bmax[inner])
    # points all over each triangle lie in the leaf box of one of its references
    rng = np.random.default_rng(SEED)
    bary = np.vstack([np.eye(3), [[.5, .5, 0], [0, .5, .5], [.5, 0, .5], [1 / 3] * 3],
                      rng.dirichlet([1, 1, 1], 24)])
    q = s.tris                                     # the rounded vertices, per reference
    pts = np.einsum("kv,rvx->rkx", bary, q)        # (references, points, 3)
    inside = np.all((pts >= c.bmin[owner][:, None]) & (pts <= c.bmax[owner][:, None]), axis=2)
    covered = np.zeros((1500, len(bary)), dtype=bool)
    np.logical_or.at(covered, s.prim_id, inside)
    assert covered.all()
    # some leaf box does not hold its whole triangle: the split cut it
    whole = np.all((q.min(axis=1) >= c.bmin[owner]) & (q.max(axis=1) <= c.bmax[owner]), axis=1)
    assert not whole.all()


@pytest.mark.parametrize("arch", ["two", "single", "paper"])
def test_build_options_keep_every_answer(arch):
    from model.rays import make_rays
    from model.traverse import traverse
    tris = slivers(1200)
    rng = np.random.default_rng(SEED + 1)
    org = rng.uniform(-9, 9, (3000, 3))
    dirn = rng.uniform(-5, 5, (3000, 3)) - org
    kind = (rng.random(3000) < 0.3).astype(np.int8)        # any-hit rays too
    rays = make_rays(org, dirn, 0.0, np.inf, kind, FP32)
    base = traverse(arch, bvh.build_scene(tris, FP32), rays)
    assert base.hit.sum() > 300
    for build in (bvh.Build(spatial=0.5), bvh.Build(pass_cost=0.25), bvh.Build(pass_cost=1.0, spatial=0.3),
                  bvh.Build(leaf_size=8, pass_cost=4.0)):
        r = traverse(arch, bvh.build_scene(tris, FP32, build), rays)
        # every ray hits or misses as before; a closest-hit ray hits the same
        # triangle at the same t (an any-hit ray may stop at another one)
        assert np.array_equal(r.hit, base.hit), build
        closest = kind == 0
        assert np.array_equal(r.prim[closest], base.prim[closest]), build
        assert np.array_equal(r.t[closest & r.hit], base.t[closest & base.hit]), build
    sp = traverse(arch, bvh.build_scene(tris, FP32, bvh.Build(spatial=0.5)), rays)
    assert sp.counters["tri_tests"] < base.counters["tri_tests"]


def test_pass_cost_sets_the_leaves():
    tris = scene_of(3000).tris
    def leaves(build):
        c = bvh.build_scene(tris, FP32, build).classic
        return c.count[c.count > 0]
    split_all = leaves(bvh.Build(pass_cost=0.0))       # a pass costs nothing: split all
    assert split_all.max() == 1
    dear = leaves(bvh.Build(leaf_size=8, pass_cost=100.0))
    assert dear.max() == 8 and dear.mean() > 4 * leaves(bvh.Build(leaf_size=8, pass_cost=0.25)).mean()
    assert leaves(bvh.Build(leaf_size=8)).min() >= 1 and leaves(bvh.Build(leaf_size=8)).max() <= 8


def test_zero_area_triangles_dropped_and_counted():
    tris = scene_of(500).tris.copy()
    tris[10, 2] = tris[10, 1]                              # coincident vertices
    tris[20] = [[1, 1, 1], [2, 3, 4], [3, 5, 7]]           # collinear
    tris[30] = tris[30, :1]                                 # a point
    assert bvh.degenerate(tris).sum() == 3
    near = tris[40].copy()
    near[2] = near[1] + np.array([0, 0, 2.0 ** -20])        # thin, not degenerate
    assert not bvh.degenerate(near[None])[0]
    s = bvh.build_scene(tris, FP32, bvh.Build(drop_degenerate=True))
    assert s.dropped == 3 and len(s.tris) == 497 and s.triangles == 500
    assert not {10, 20, 30} & set(s.prim_id.tolist())
    with pytest.raises(ValueError, match="every triangle has zero area"):
        bvh.build_scene(np.repeat(tris[30:31], 4, axis=0), FP32, bvh.Build(drop_degenerate=True))


def test_parse_build():
    base = bvh.Build(leaf_size=4)
    assert bvh.parse_build("", base) == base
    b = bvh.parse_build("spatial=0.3, pass_cost=1, leaf_size=6,drop_degenerate=1", base)
    assert b == bvh.Build(6, 1.0, 0.3, True)
    assert bvh.parse_build("pass_cost=none", b).pass_cost is None
    for bad, msg in (("spatial", "not key=value"), ("bins=8", "unknown option 'bins'"),
                     ("drop_degenerate=yes", "not key=value"), ("leaf_size=0", "leaf_size=0"),
                     ("spatial=-1", "spatial=-1.0")):
        with pytest.raises(ValueError, match=msg):
            bvh.parse_build(bad, base)


def test_spatial_builds_are_cached(tmp_path):
    tris = slivers(600)
    build = bvh.Build(spatial=0.3)
    a = bvh.build_scene(tris, FP32, build, cache=tmp_path)
    kept = list(tmp_path.glob("bvh-*.npz"))
    assert len(kept) == 1
    b = bvh.build_scene(tris, FP32, build, cache=tmp_path)        # read back
    assert np.array_equal(a.tris, b.tris) and np.array_equal(a.prim_id, b.prim_id)
    for f in ("bmin", "bmax", "child", "count", "parent"):
        assert np.array_equal(getattr(a.classic, f), getattr(b.classic, f))
    bvh.build_scene(tris, FP32, bvh.Build(spatial=0.2), cache=tmp_path)
    assert len(list(tmp_path.glob("bvh-*.npz"))) == 2               # other options, another entry
    bvh.build_scene(tris, FP32, bvh.Build(), cache=tmp_path)
    assert len(list(tmp_path.glob("bvh-*.npz"))) == 2               # quick builds are not kept
