# SPDX-License-Identifier: MIT
"""The numerical hard cases of ../shared/ROBUSTNESS.md on the golden model.

Every case of model/robustness.py at every configuration of `make accuracy`
(which cases each gets right is asserted), and two larger runs: T10/B6 on
200,000 edge- and vertex-aimed rays against an RNE box test, and T1/T2/T8 from
random points inside a second closed mesh.  The RTL runs the T10 vectors too
(tb/geom/test_geom_units.py)."""
from __future__ import annotations

import numpy as np
import pytest

from model import bvh, geometry as G, robustness
from model.accuracy import CONFIGS
from model.fp import FP32
from model.rays import make_rays
from model.robustness import edge_aimed_case
from model.traverse import traverse

from .conftest import SEED


@pytest.mark.parametrize("tri_test", [G.WATERTIGHT, G.MT])
def test_t10_b6_box_test_conservative_for_the_triangle_test(tri_test):
    """A triangle the IST hits is never culled by its own box (watertight test);
    Moller-Trumbore reports hits slightly outside the exact triangle, which a tight
    box may cull: measured and bounded."""
    n = 200000
    tri, r = edge_aimed_case(n, SEED)
    num = G.Numerics(FP32, G.BOX_DIRECTED, tri_test)
    ok, t, _, _ = G.ray_tri(r.org, r.dir, r.k, r.shear, tri[:, 0], tri[:, 1], tri[:, 2], num)
    hit = ok & (t >= 0)
    bh, _ = G.ray_box(r.org, r.inv, r.tmin, r.tmax, tri.min(1), tri.max(1), num)
    culled = int(np.sum(hit & ~bh))
    rne = G.Numerics(FP32, G.BOX_RNE, tri_test, box_ulps=0)
    bh0, _ = G.ray_box(r.org, r.inv, r.tmin, r.tmax, tri.min(1), tri.max(1), rne)
    culled_rne = int(np.sum(hit & ~bh0))
    print(f"\n{tri_test}: {hit.sum()} edge/vertex hits; culled by box: directed+2ulp {culled}, "
          f"RNE {culled_rne}")
    assert culled_rne > culled  # the hard case is real: the plain RNE test does cull
    if tri_test == G.WATERTIGHT:
        assert culled == 0
    else:
        assert culled <= 0.005 * hit.sum()


def closed_shared_edge_mesh(n=64):
    """A closed, watertight triangulated sphere (octahedron subdivided)."""
    from model.procedural import sphere
    return sphere((0.0, 0.0, 0.0), 1.0, n, n // 2)


@pytest.mark.parametrize("offset", [0.0, 1e5])
def test_t1_t2_t8_closed_mesh_from_inside_never_escapes_watertight(offset):
    rng = np.random.default_rng(SEED)
    tris = closed_shared_edge_mesh() * (1000.0 if offset else 1.0) + offset
    s = bvh.build_scene(tris)
    n = 20000
    o = np.full((n, 3), offset) + rng.normal(0, 0.05 * (1000 if offset else 1), (n, 3))
    d = rng.normal(size=(n, 3))
    # aim a third of the rays exactly at vertices (fans) and edges of the mesh
    v = s.tris[rng.integers(0, len(s.tris), n // 3), rng.integers(0, 3, n // 3)]
    d[: n // 3] = v - o[: n // 3]
    r = make_rays(o, d)
    wt = traverse("two", s, r, G.Numerics(tri_test=G.WATERTIGHT))
    mt = traverse("two", s, r, G.Numerics(tri_test=G.MT))
    print(f"\noffset {offset:g}: escapes watertight {np.sum(~wt.hit)}, Moller-Trumbore {np.sum(~mt.hit)} of {n}")
    assert wt.hit.all()


# What each configuration of `make accuracy` gets wrong among ROBUSTNESS.md's cases
# (model/robustness.py), measured: a configuration that newly passes or fails a
# case fails this test, so the table in the README cannot go stale unnoticed.
WRONG = {
    "fp32": {"T1-T2-T8", "T10-B6"},             # Moller-Trumbore: leaks, hits outside the box
    "8/15": {"T1-T2-T8", "T7", "T9", "T10-B6"},   # + slivers' t error, one shadow self-hit
    "5/10": {"T1-T2-T8", "T7", "T10-B6"},
    "wt": set(),
    "box-rne": {"T1-T2-T8", "T10-B6"},
    "ulps0": {"T1-T2-T8", "T10-B6"},
    "ulps1": {"T1-T2-T8", "T10-B6"},
    "8/15-wt": {"T7", "T9"},
    "5/10-wt": {"T7", "T10-B6"},                # 1/d flushed to 0 and the shear's rounding at 5/10
    "5/10-wt-rne-ulps0": {"T1-T2-T8", "T7", "T10-B6"},
    # the box format alone, FP32 triangles: its origin rounded both ways keeps the box
    # test conservative (8/15 loses nothing); 5/10's exponent does not reach 1/d for
    # |d| > 2^14 (flushed to 0) or values near 2^-14, so edge hits are culled
    "box8/15": {"T1-T2-T8"},                   # coarser boxes hold even MT's edge hits
    "box8/15-wt": set(),
    "box5/10": {"T1-T2-T8", "T10-B6"},
    "box5/10-wt": {"T10-B6"},
    "box5/10-ulps0": {"T1-T2-T8", "T10-B6"},
    # the formats whose packed records take 32 bytes: 8/17 triangles lose what 8/15
    # loses (slivers' t error, shadow self-hits); 6/9 boxes reach 1/d where 5/10's
    # flush, so they cull no edge hit
    "8/17": {"T1-T2-T8", "T7", "T9", "T10-B6"},
    "8/17-wt": {"T7", "T9"},
    "8/17+box5/10": {"T1-T2-T8", "T7", "T9", "T10-B6"},
    "8/17+box5/10-wt": {"T7", "T9", "T10-B6"},
    "8/15+box5/10-wt": {"T7", "T9", "T10-B6"},
    "box6/9": {"T1-T2-T8"},                    # like 8/15 boxes: they hold MT's edge hits
    "8/17+box6/9": {"T1-T2-T8", "T7", "T9"},
    "8/17+box6/9-wt": {"T7", "T9"},
    # quantized nodes: a grid under every node's boxes, rounded outward, changes no
    # case (T10-B6 tests each triangle's own box, no BVH)
    "box8/15-q8": {"T1-T2-T8"},
    "box8/15-q6": {"T1-T2-T8"},
    "box8/15-q10": {"T1-T2-T8"},
    "8/17+box8/15-q8": {"T1-T2-T8", "T7", "T9"},
    "8/17+box8/15-q8-wt": {"T7", "T9"},
    "8/17+box5/10-q10-wt": {"T7", "T9", "T10-B6"},
    "box8/13-q8": {"T1-T2-T8"},
    "8/17+box8/13-q8-wt": {"T7", "T9"},
    "8/17+box8/12-q8-wt": {"T7", "T9"},
}


@pytest.mark.parametrize("config", list(CONFIGS))
def test_robustness_cases_per_configuration(config):
    res = robustness.run(CONFIGS[config])
    assert set(robustness.wrong_cases(res)) == WRONG[config], {k: v for k, v in res.items() if not v["right"]}
    # what every configuration must get right whatever its format and tests
    assert {"B1-B3", "B4-B5", "B7", "B8", "B9", "B10", "B11", "T3", "T5-T6"}.isdisjoint(WRONG[config])
    num = CONFIGS[config]
    if num.tri_test == G.WATERTIGHT and num.box_rounding == G.BOX_DIRECTED:
        assert all(v == 0 for v in res["T1-T2-T8"]["leaks"].values())
    if num.tri_test == G.MT and num.bfmt.exp_w >= num.fmt.exp_w:
        assert res["T10-B6"]["culled"] <= 0.005 * res["T10-B6"]["hits"]


def test_narrow_box_exponent_culls_through_flushed_inverses():
    """Why box5/10-wt culls edge hits (T10-B6) that box8/15-wt keeps: nearly all of
    them are rays whose 1/d on some axis is below 5/10's least normal and flushed to
    0; the rest meet values near 2^-14 that flush too.  8/15 boxes cull none, nor do
    6/9 boxes, as narrow as 5/10's but with an exponent that reaches 2^-30."""
    from model import fp
    out = {}
    for name in ("box5/10-wt", "box8/15-wt", "8/17+box6/9-wt"):
        num = CONFIGS[name]
        tri, r = robustness.edge_aimed_case(40000, robustness.SEED, fmt=num.fmt, box_fmt=num.box_fmt)
        ok, t, _, _ = G.ray_tri(r.org, r.dir, r.k, r.shear, tri[:, 0], tri[:, 1], tri[:, 2], num)
        lo, hi = fp.quantize(tri.min(1), num.bfmt, fp.RDN), fp.quantize(tri.max(1), num.bfmt, fp.RUP)
        bh, _ = G.ray_box(r.borg_min, r.inv, r.btmin, r.btmax, lo, hi, num, r.borg_max)
        culled = ok & (t >= 0) & ~bh
        flushed = np.any((r.inv == 0) & (r.dir != 0), axis=1)
        out[name] = (int(culled.sum()), int((culled & flushed).sum()))
    print(f"\nculled (of them through a flushed 1/d): {out}")
    assert out["box8/15-wt"] == (0, 0) and out["8/17+box6/9-wt"] == (0, 0)
    n, by_flush = out["box5/10-wt"]
    assert n > 0 and by_flush >= 0.95 * n
