# SPDX-License-Identifier: MIT
"""Dual and single ray-AABB units and the IST datapath, bit-exact with the model,
plus the ROBUSTNESS.md hard cases through the RTL with the right behaviour asserted."""
from __future__ import annotations

import os

import cocotb
import numpy as np
import pytest

from model import geometry as G
from model.robustness import edge_aimed_case
from model.fp import Format
from tb.common import sim
from tb.common.stream import FORMATS, SEED, VECTORS, reset, stream
from tb.geom import vectors as V


def _numerics(fmt):
    directed = int(os.environ.get("DIRECTED", "1"))
    return G.Numerics(fmt, G.BOX_DIRECTED if directed else G.BOX_RNE,
                      G.WATERTIGHT if os.environ.get("TRI_TEST", "0") == "1" else G.MT,
                      box_ulps=int(os.environ.get("BOX_ULPS", "2")))


def _check(name, got, want, inputs, labels=None):
    bad = np.nonzero(np.asarray(got, dtype=object) != np.asarray(want, dtype=object))[0]
    if len(bad):
        i = int(bad[0])
        lab = f" ({labels[i]})" if labels else ""
        raise AssertionError(f"{name}: {len(bad)} of {len(want)} differ; first at vector {i}{lab}: "
                             f"inputs {inputs[i]} expected {want[i]:#x} got {got[i]:#x} (seed {SEED})")


@cocotb.test()
async def box_vectors(dut):
    unit = os.environ["UNIT"]
    fmt = Format(int(os.environ["EXP_W"]), int(os.environ["MAN_W"]))
    n = int(os.environ.get("N", "10000"))
    num = _numerics(fmt)
    rng = np.random.default_rng([SEED, fmt.exp_w, fmt.man_w, 7])
    cases = V.box_directed(fmt)
    o, d, tmin, tmax, lo, hi = V.box_random(fmt, n, rng)
    nd = len(cases)
    o = np.concatenate([np.array([c[0] for c in cases], float), o])
    d = np.concatenate([np.array([c[1] for c in cases], float), d])
    tmin = np.concatenate([np.array([c[2] for c in cases], float), tmin])
    tmax = np.concatenate([np.array([c[3] for c in cases], float), tmax])
    lo = np.concatenate([np.array([c[4] for c in cases], float), lo])
    hi = np.concatenate([np.array([c[5] for c in cases], float), hi])
    r, lo, hi, hit, entry = V.box_expect(fmt, o, d, tmin, tmax, lo, hi, num)
    # the second box of the dual unit: the first one's mirror image, shifted
    lo2, hi2 = np.roll(lo, 1, axis=0), np.roll(hi, 1, axis=0)
    _, _, _, hit2, entry2 = V.box_expect(fmt, o, d, tmin, tmax, lo2, hi2, num)
    col = {"s_org_min": V.pack3(r.borg_min, fmt), "s_org_max": V.pack3(r.borg_max, fmt),
           "s_inv": V.pack3(r.inv, fmt), "s_tmin": V.enc(r.tmin, fmt), "s_tmax": V.enc(r.tmax, fmt)}
    if unit == "tni_ray_aabb2":
        col.update({"s_lmin": V.pack3(lo, fmt), "s_lmax": V.pack3(hi, fmt),
                    "s_rmin": V.pack3(lo2, fmt), "s_rmax": V.pack3(hi2, fmt)})
        outs = ["m_hit_l", "m_hit_r", "m_entry_l", "m_entry_r"]
        want = [hit.astype(int).tolist(), hit2.astype(int).tolist(), V.enc(entry, fmt), V.enc(entry2, fmt)]
    else:
        col.update({"s_bmin": V.pack3(lo, fmt), "s_bmax": V.pack3(hi, fmt)})
        outs = ["m_hit", "m_entry"]
        want = [hit.astype(int).tolist(), V.enc(entry, fmt)]
    inputs = [dict(zip(col, vals)) for vals in zip(*col.values())]
    labels = [c[7] for c in cases] + ["random"] * n
    await reset(dut)
    got, stats = await stream(dut, inputs, outs, float(os.environ.get("IDLE", "0.2")),
                              float(os.environ.get("STALL", "0.2")))
    got = list(zip(*got))
    for j, name in enumerate(outs):
        _check(f"{unit} {fmt.name} {name}", list(got[j]), want[j], inputs, labels)
    # the right behaviour of every directed case, as the RTL computed it
    for i, c in enumerate(cases):
        if c[6] is not None:
            assert got[0][i] == int(c[6]), f"{c[7]}: RTL hit={got[0][i]}, right answer {c[6]}"
    if os.environ.get("IDLE") == "0" and os.environ.get("STALL") == "0":
        assert stats["accept_span"] == len(inputs), stats
    dut._log.info(f"{unit} {fmt.name}: {len(inputs)} vectors ({nd} directed) bit-exact, "
                  f"{int(np.sum(got[0]))} hits, {stats['cycles']} cycles")


def ist_inputs(fmt, r, tri, has, anyh):
    return {"s_org": V.pack3(r.org, fmt), "s_dir": V.pack3(r.dir, fmt),
            "s_k": [int(a) | (int(b) << 2) | (int(c) << 4) for a, b, c in r.k],
            "s_shear": V.pack3(r.shear, fmt), "s_v0": V.pack3(tri[:, 0], fmt),
            "s_v1": V.pack3(tri[:, 1], fmt), "s_v2": V.pack3(tri[:, 2], fmt),
            "s_tmin": V.enc(r.tmin, fmt), "s_tmax": V.enc(r.tmax, fmt),
            "s_has_hit": has.astype(int).tolist(), "s_any_hit": anyh.astype(int).tolist()}


def tri_directed(fmt):
    """ROBUSTNESS T1-T3, T5-T8 vectors: (tri, org, dir, case, group, expectation).

    Expectations: 'miss' (this vector must miss), 'group-hit' (at least one vector
    of its group hits: a ray through a shared edge or vertex, watertight only)."""
    out = []
    # T1: a ray through the edge shared by two triangles; T2: through a fan's vertex
    # far from the origin (T8): 1e5 where the format reaches it, else near its range
    far = 1e5 if fmt.max_finite > 1e10 else 64.0
    for off in (0.0, far):
        quad = np.array([[[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[1, 0, 0], [1, 1, 0], [0, 1, 0]]], float)
        s = (1000.0 if off > 1e4 else 8.0) if off else 1.0
        for gi, (px, py) in enumerate([(0.5, 0.5), (0.25, 0.75), (0.7, 0.3)]):
            for tri in quad:
                out.append((tri * s + off, np.array([px * s + off, py * s + off, -1 * s + off]),
                            np.array([0.01 * gi, -0.02 * gi, 1.0]) * s, "T1 shared edge",
                            f"e{off}{gi}", "group-hit"))
        fan = []
        for j in range(6):
            a0, a1 = 2 * np.pi * j / 6, 2 * np.pi * (j + 1) / 6
            fan.append(np.array([[0, 0, 0], [np.cos(a0), np.sin(a0), 0.3], [np.cos(a1), np.sin(a1), 0.3]]))
        for tri in fan:
            out.append((tri * s + off, np.array([0, 0, -2.0]) * s + off, np.array([0, 0, 1.0]) * s,
                        "T2 fan vertex", f"v{off}", "group-hit"))
    # T5: degenerate triangles; T6: ray parallel to / in the plane
    deg = [np.array([[0, 0, 1], [1, 1, 1], [2, 2, 1]], float), np.array([[0, 0, 1], [0, 0, 1], [1, 0, 1]], float),
           np.array([[0, 0, 1]] * 3, float)]
    for tri in deg:
        for o in ([0.5, 0.5, 0], [0.0, 0.0, 0], [1, 1, 0]):
            out.append((tri, np.array(o, float), np.array([0, 0, 1.0]), "T5 degenerate", None, "miss"))
    out.append((np.array([[-1, -1, 1], [1, -1, 1], [0, 1, 1]], float), np.array([0, 0, 0.5]),
                np.array([1.0, 0, 0]), "T6 parallel", None, "miss"))
    out.append((np.array([[-1, 0, -1], [1, 0, -1], [0, 0, 1]], float), np.array([0, 0, -3.0]),
                np.array([0, 0, 1.0]), "T6 in plane", None, "miss"))
    out = [c + ({},) for c in out]
    # T3/B8: one tie rule: t == tmax is accepted before the first hit, not after it;
    # t == tmin is accepted (t = 1 exactly here)
    flat = np.array([[-1, -1, 1], [3, -1, 1], [-1, 3, 1]], float)
    o, d = np.array([0.2, 0.2, 0.0]), np.array([0, 0, 1.0])
    one_up = 1.0 + 2.0 ** -fmt.man_w   # the next value above 1 in the format
    for extra, want in [({"tmax": 1.0}, "accept"), ({"tmax": 1.0, "has": True}, "reject"),
                        ({"tmin": 1.0}, "accept"), ({"tmin": one_up}, "reject"),
                        ({"tmax": 1.0, "has": True, "any": True}, "accept")]:
        out.append((flat, o, d, "T3/B8 tie rule", None, want, extra))
    # T7: needles and slivers from 1e-8 to 1e8 where the format reaches: hits found
    rng = np.random.default_rng(SEED + 5)
    for scale in (1e-8, 1e-3, 1.0, 1e3, 1e8):
        if scale * 1e3 > fmt.max_finite or scale < fmt.min_normal * 1e6:
            continue
        for _ in range(40):
            a = rng.normal(size=3)
            b = a + rng.normal(0, 1e-2, 3)
            base = rng.uniform(-1, 1, 3)
            tri = np.stack([base, base + a, base + b]) * scale
            w = rng.dirichlet([3, 3, 3])
            p = w @ tri
            nrm = np.cross(tri[1] - tri[0], tri[2] - tri[0])
            nrm /= np.linalg.norm(nrm)
            out.append((tri, p + nrm * scale, -nrm * scale, "T7 sliver", f"s{scale}", "mostly-hit", {}))
    return out


@cocotb.test()
async def ist_vectors(dut):
    fmt = Format(int(os.environ["EXP_W"]), int(os.environ["MAN_W"]))
    n = int(os.environ.get("N", "10000"))
    num = _numerics(fmt)
    rng = np.random.default_rng([SEED, fmt.exp_w, fmt.man_w, 11])
    dcases = tri_directed(fmt)
    tri, o, d, tmin, tmax, has, anyh = V.tri_random(fmt, n, rng)
    nd = len(dcases)
    tri = np.concatenate([np.array([c[0] for c in dcases]), tri])
    o = np.concatenate([np.array([c[1] for c in dcases]), o])
    d = np.concatenate([np.array([c[2] for c in dcases]), d])
    ex = [c[6] for c in dcases]
    tmin = np.concatenate([[e.get("tmin", 0.0) for e in ex], tmin])
    tmax = np.concatenate([[e.get("tmax", np.inf) for e in ex], tmax])
    has = np.concatenate([np.array([e.get("has", False) for e in ex], bool), has])
    anyh = np.concatenate([np.array([e.get("any", False) for e in ex], bool), anyh])
    r, tq, ok, acc, t, u, v = V.tri_expect(fmt, tri, o, d, tmin, tmax, has, anyh, num)
    col = ist_inputs(fmt, r, tq, has, anyh)
    inputs = [dict(zip(col, vals)) for vals in zip(*col.values())]
    outs = ["m_ok", "m_accept", "m_t", "m_u", "m_v"]
    await reset(dut)
    got, stats = await stream(dut, inputs, outs, float(os.environ.get("IDLE", "0.2")),
                              float(os.environ.get("STALL", "0.2")))
    got = list(zip(*got))
    labels = [c[3] for c in dcases] + ["random"] * n
    _check("m_ok", list(got[0]), ok.astype(int).tolist(), inputs, labels)
    _check("m_accept", list(got[1]), acc.astype(int).tolist(), inputs, labels)
    for j, (name, val) in enumerate([("m_t", t), ("m_u", u), ("m_v", v)]):
        # only meaningful where ok; elsewhere still bit-exact (same datapath)
        _check(name, list(got[2 + j]), V.enc(val, fmt), inputs, labels)
    groups, slivers = {}, {}
    for i, c in enumerate(dcases):
        if c[5] == "miss":
            assert got[0][i] == 0, f"{c[3]}: vector {i} hit, a miss is right"
        elif c[5] in ("accept", "reject"):
            assert got[1][i] == int(c[5] == "accept"), f"{c[3]} {c[6]}: RTL accept={got[1][i]}"
        elif c[5] == "group-hit":
            groups.setdefault(c[4], []).append(got[0][i])
        elif c[5] == "mostly-hit":
            slivers.setdefault(c[4], []).append(got[0][i])
    for g, hits in slivers.items():
        assert np.mean(hits) >= 0.95, f"T7 slivers at scale {g}: only {np.mean(hits):.2f} hit"
    if num.tri_test == G.WATERTIGHT:
        for g, hits in groups.items():
            assert any(hits), f"watertight: a ray through a shared edge/vertex ({g}) found no triangle"
    if os.environ.get("IDLE") == "0" and os.environ.get("STALL") == "0":
        assert stats["accept_span"] == len(inputs), stats
    dut._log.info(f"ist {num.tri_test} {fmt.name}: {len(inputs)} vectors ({nd} directed) bit-exact, "
                  f"{int(np.sum(got[0]))} hits, {stats['cycles']} cycles")


# ------------------------------------------------------------------ pytest side

SIMS = [s for s in ("icarus", "verilator") if sim.have(s)]
N_BY_SIM = VECTORS


# One build per parameter set, shared by every test that runs it (the test's own
# test_dir keeps its logs apart).

def _run_box(simulator, unit, fmt, n, directed=1, box_ulps=2, stages=2,
             testcase="box_vectors", test_dir=None, **env):
    sim.run(sim=simulator, toplevel=unit, modules=sim.rtl_closure(unit),
            test_module="tb.geom.test_geom_units", testcase=testcase, test_dir=test_dir,
            parameters={"EXP_W": fmt[0], "MAN_W": fmt[1], "DIRECTED": directed,
                        "BOX_ULPS": box_ulps, "STAGES": stages},
            build_id=f"{unit}-{fmt[0]}-{fmt[1]}-d{directed}-u{box_ulps}-s{stages}",
            extra_env={"UNIT": unit, "EXP_W": fmt[0], "MAN_W": fmt[1], "N": n, "SEED": SEED,
                       "DIRECTED": directed, "BOX_ULPS": box_ulps, **env})


def _run_ist(simulator, fmt, n, tri_test=0, stages=None, testcase="ist_vectors",
             test_dir=None, **env):
    stages = stages or sim.ist_stages_default(tri_test == 1)   # the RTL's default
    sim.run(sim=simulator, toplevel="tni_ist_dp",
            modules=sim.rtl_closure("tni_ist_dp"),
            test_module="tb.geom.test_geom_units", testcase=testcase, test_dir=test_dir,
            parameters={"EXP_W": fmt[0], "MAN_W": fmt[1], "TRI_TEST": tri_test, "STAGES": stages},
            build_id=f"tni_ist_dp-{fmt[0]}-{fmt[1]}-t{tri_test}-s{stages}",
            extra_env={"UNIT": "tni_ist_dp", "EXP_W": fmt[0], "MAN_W": fmt[1], "N": n,
                       "SEED": SEED, "TRI_TEST": tri_test, **env})


@pytest.mark.parametrize("simulator", SIMS)
@pytest.mark.parametrize("fmt", FORMATS, ids=lambda f: f"{f[0]}-{f[1]}")
@pytest.mark.parametrize("unit", ["tni_ray_aabb2", "tni_ray_aabb1"])
def test_ray_aabb(unit, fmt, simulator):
    _run_box(simulator, unit, fmt, N_BY_SIM[simulator])


@pytest.mark.parametrize("unit", ["tni_ray_aabb2", "tni_ray_aabb1"])
def test_ray_aabb_every_cut(unit):
    """Registers at every cut point of the box test (tni_stages.vh) and one at the
    output, under random idle and stall cycles: operands that wait for their use
    (tmin, tmax, 1/d, the sideband) stay with their ray."""
    simulator = "verilator" if "verilator" in SIMS else SIMS[0]
    _run_box(simulator, unit, (8, 23), N_BY_SIM[simulator] // 4, stages=7)


@pytest.mark.parametrize("simulator", SIMS)
def test_ray_aabb_rne_no_margin(simulator):
    _run_box(simulator, "tni_ray_aabb2", (8, 23), N_BY_SIM[simulator] // 10, directed=0, box_ulps=0)


@pytest.mark.parametrize("simulator", SIMS)
@pytest.mark.parametrize("fmt", FORMATS, ids=lambda f: f"{f[0]}-{f[1]}")
@pytest.mark.parametrize("tri_test", [0, 1], ids=["mt", "wt"])
def test_ist(tri_test, fmt, simulator):
    # Icarus runs the whole IST datapath slowly: a quarter of its vectors show it
    # agrees (Verilator runs them all)
    n = N_BY_SIM[simulator] // (4 if simulator == "icarus" else 1)
    _run_ist(simulator, fmt, n, tri_test)


@pytest.mark.parametrize("stages", [1, 9])
@pytest.mark.parametrize("tri_test", [0, 1], ids=["mt", "wt"])
def test_ist_stage_counts(tri_test, stages):
    """The IST datapath combinational (its one register at the output) and with a
    few registers placed by tni_ist_cuts, so that operands wait for their use."""
    simulator = "verilator" if "verilator" in SIMS else SIMS[0]
    _run_ist(simulator, (8, 23), N_BY_SIM[simulator] // 4, tri_test, stages=stages)


@pytest.mark.parametrize("simulator", SIMS)
def test_geom_full_throughput(simulator):
    _run_box(simulator, "tni_ray_aabb2", (8, 23), 1000, stages=7, IDLE=0, STALL=0)
    _run_box(simulator, "tni_ray_aabb1", (8, 23), 1000, stages=3, IDLE=0, STALL=0)
    _run_ist(simulator, (8, 23), 1000, 1, stages=4, IDLE=0, STALL=0)


@cocotb.test()
async def ray_valid_vectors(dut):
    """ROBUSTNESS B9: NaN/Inf fields, zero direction, tmin > tmax -> not traced."""
    fmt = Format(int(os.environ["EXP_W"]), int(os.environ["MAN_W"]))
    rng = np.random.default_rng([SEED, 13])
    inf, nan = np.inf, np.nan
    rows = [  # org, dir, tmin, tmax, right answer
        ([0, 0, 0], [0, 0, 1], 0, inf, True), ([0, 0, 0], [0, 0, 1], 0, 5, True),
        ([nan, 0, 0], [0, 0, 1], 0, inf, False), ([0, inf, 0], [0, 0, 1], 0, inf, False),
        ([0, 0, 0], [0, nan, 1], 0, inf, False), ([0, 0, 0], [-inf, 0, 1], 0, inf, False),
        ([0, 0, 0], [0, 0, 0], 0, inf, False), ([0, 0, 0], [-0.0, 0, 1e-40], 0, inf, False),
        ([0, 0, 0], [0, 0, 1], nan, inf, False), ([0, 0, 0], [0, 0, 1], 0, nan, False),
        ([0, 0, 0], [0, 0, 1], inf, inf, False), ([0, 0, 0], [0, 0, 1], -inf, inf, False),
        ([0, 0, 0], [0, 0, 1], 3, 2, False), ([0, 0, 0], [0, 0, 1], 2, 2, True),
    ]
    n = 2000
    o = np.concatenate([np.array([r[0] for r in rows], float), rng.normal(size=(n, 3))])
    d = np.concatenate([np.array([r[1] for r in rows], float), rng.normal(size=(n, 3))])
    tmin = np.concatenate([np.array([r[2] for r in rows], float), rng.uniform(-1, 2, n)])
    tmax = np.concatenate([np.array([r[3] for r in rows], float), rng.uniform(0, 3, n)])
    for arr in (o, d):
        m = rng.random(arr[len(rows):].shape) < 0.02
        arr[len(rows):][m] = rng.choice([nan, inf, -inf, 0.0], m.sum())
    from model.rays import make_rays
    r = make_rays(o, d, tmin, tmax, 0, fmt)
    want = G.ray_valid(r.org, r.dir, r.tmin, r.tmax).astype(int).tolist()
    col = {"s_org": V.pack3(r.org, fmt), "s_dir": V.pack3(r.dir, fmt),
           "s_tmin": V.enc(r.tmin, fmt), "s_tmax": V.enc(r.tmax, fmt)}
    inputs = [dict(zip(col, vals)) for vals in zip(*col.values())]
    await reset(dut)
    got, _ = await stream(dut, inputs, ["m_ray_ok"], 0.2, 0.2)
    got = [g[0] for g in got]
    _check("m_ray_ok", got, want, inputs)
    for i, row in enumerate(rows):
        assert got[i] == int(row[4]), f"B9 row {i}: RTL says {got[i]}, right answer {row[4]}"


@pytest.mark.parametrize("simulator", SIMS)
@pytest.mark.parametrize("fmt", FORMATS, ids=lambda f: f"{f[0]}-{f[1]}")
def test_ray_valid(fmt, simulator):
    sim.run(sim=simulator, toplevel="tni_ray_valid", modules=sim.rtl_closure("tni_ray_valid"),
            test_module="tb.geom.test_geom_units", testcase="ray_valid_vectors",
            parameters={"EXP_W": fmt[0], "MAN_W": fmt[1]},
            build_id=f"tni_ray_valid-{fmt[0]}-{fmt[1]}",
            extra_env={"EXP_W": fmt[0], "MAN_W": fmt[1], "SEED": SEED})


# ------------------------------------------------ T10 / B6: box vs triangle, RTL

T10_N = int(os.environ.get("T10_N", "20000"))


@cocotb.test()
async def t10_vectors(dut):
    """Edge- and vertex-aimed rays through one unit; the RTL's answers go to a file
    for test_t10_box_conservative_for_triangle_rtl to compare across units."""
    unit = os.environ["UNIT"]
    fmt = Format(int(os.environ["EXP_W"]), int(os.environ["MAN_W"]))
    tri, r = edge_aimed_case(T10_N, SEED, fmt=fmt)
    if unit == "tni_ray_aabb1":
        col = {"s_org_min": V.pack3(r.org, fmt), "s_org_max": V.pack3(r.org, fmt),
               "s_inv": V.pack3(r.inv, fmt), "s_tmin": V.enc(r.tmin, fmt), "s_tmax": V.enc(r.tmax, fmt),
               "s_bmin": V.pack3(tri.min(1), fmt), "s_bmax": V.pack3(tri.max(1), fmt)}
        outs = ["m_hit"]
    else:
        n = len(r)
        col = ist_inputs(fmt, r, tri, np.zeros(n, bool), np.zeros(n, bool))
        outs = ["m_accept"]
    inputs = [dict(zip(col, vals)) for vals in zip(*col.values())]
    await reset(dut)
    got, _ = await stream(dut, inputs, outs, 0.1, 0.1)
    np.save(os.environ["T10_OUT"], np.array([g[0] for g in got], dtype=np.int8))


@pytest.mark.parametrize("simulator", SIMS[-1:])
def test_t10_box_conservative_for_triangle_rtl(simulator):
    """ROBUSTNESS T10/B6 through the RTL: a triangle the IST accepts is never culled
    by the single ray-AABB unit testing its bounds (watertight IST); for
    Moller-Trumbore the count is measured and bounded as in the model test.  The
    box unit runs the vectors once for both triangle tests."""
    out = sim.BUILD / "t10"
    out.mkdir(parents=True, exist_ok=True)
    fb = out / f"box-{simulator}.npy"
    _run_box(simulator, "tni_ray_aabb1", (8, 23), 0, testcase="t10_vectors",
             test_dir=out / "box", T10_N=T10_N, T10_OUT=fb)
    box = np.load(fb)
    for tri_test in (1, 0):
        fi = out / f"ist{tri_test}-{simulator}.npy"
        _run_ist(simulator, (8, 23), 0, tri_test, testcase="t10_vectors",
                 test_dir=out / f"ist{tri_test}", T10_N=T10_N, T10_OUT=fi)
        ist = np.load(fi)
        culled = int(np.sum((ist == 1) & (box == 0)))
        print(f"\nRTL T10 ({'watertight' if tri_test else 'Moller-Trumbore'}): {int(ist.sum())} "
              f"triangle hits of {len(ist)} edge/vertex-aimed rays, {culled} culled by the box unit")
        assert ist.sum() > 0.3 * len(ist)
        if tri_test == 1:
            assert culled == 0
        else:
            assert culled <= 0.005 * ist.sum()
