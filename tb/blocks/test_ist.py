# SPDX-License-Identifier: MIT
"""tni_ist on its own, against the model's IST step (model/traverse.py _Hits.run).

Jobs of 1 to 12 triangles and one of the most a TRV can send (131,070: two
leaves of 65,535), jobs over a deck of 12 triangles in shuffled depth order that
the ray crosses (an any-hit ray's first hit is then rarely its closest),
closest-hit and any-hit rays, some with a hit already (the
job then brings its tmax and hit flag), random idle on the job input, random
backpressure on the triangle requests and the results, triangles returned in
order after a random latency.  The triangle array repeats a small random mesh,
so equal t on different triangles (the first one wins) happens throughout.
Checked: every job's result, with its tag, equal to the model's (found,
primitive, t, u, v), in order within its lane (with lanes, results of different
lanes may pass each other); each lane's triangle requests are exactly its jobs'
triangles in order (the jobs dealt as lane_of says), each job's last one marked; every triangle is tested (also
after an any-hit ray has found one: the counter equals the triangles sent); the
streams keep the valid/ready rule.  A job of zero triangles is the caller's
error: the RTL's check stops the simulation on it (test_zero_count_job_stops)."""
from __future__ import annotations

import os
import random
from types import SimpleNamespace

import cocotb
import numpy as np
import pytest
from cocotb.triggers import FallingEdge, ReadOnly, RisingEdge

from model import buses, fp, layout, procedural
from model.bvh import encode_records
from model.geometry import MT, WATERTIGHT, Numerics
from model.rays import ANY, CLOSEST, make_rays
from model.traverse import _Hits
from tb.common import sim
from tb.common.stream import SEED, RuleCheck, reset

TAG_W = 8
TRI_BASE = 0x4000
MAX_COUNT = 2 * 65535
DECK = 12
NULL = 0xFFFFFFFF


def jobs_and_model(fmt, tri_test, rng: np.random.Generator, n_jobs: int, big: bool):
    """(job fields per job, the triangle records, the model's results)."""
    # a random cloud, then a deck of large triangles across z in shuffled order: a ray
    # along z crosses every one, so the first hit and the closest differ
    cloud = procedural.random_tris(seed=SEED, n=150, spread=4.0, size=0.9)[0]
    z = rng.permutation(np.linspace(-3.0, 3.0, DECK))
    deck = np.array([[[-8, -8, zz], [8, -8, zz], [0, 8, zz]] for zz in z], dtype=float)
    base = fp.quantize(np.concatenate([cloud, deck]), fmt)
    n_ext = MAX_COUNT + 16
    tris = np.tile(base, (n_ext // len(base) + 1, 1, 1))[:n_ext]
    count = np.where(rng.random(n_jobs) < 0.2, 1, rng.integers(1, 13, n_jobs))
    start = rng.integers(0, n_ext - 12, n_jobs)
    on_deck = rng.random(n_jobs) < 0.3
    start = np.where(on_deck, len(cloud) + len(base) * rng.integers(0, 50, n_jobs), start)
    count = np.where(on_deck, DECK, count)
    if big:                                  # the largest job a TRV sends, in the middle
        count[n_jobs // 2], start[n_jobs // 2], on_deck[n_jobs // 2] = MAX_COUNT, 0, False
    # rays aimed near a triangle of their job, from outside the cloud; deck rays along z
    aim = tris[start + rng.integers(0, count), :, :].mean(axis=1)
    org = rng.uniform(-9.0, 9.0, (n_jobs, 3))
    org[on_deck] = np.column_stack([rng.uniform(-3, 3, (on_deck.sum(), 2)), np.full(on_deck.sum(), -9.0)])
    dirn = aim - org + rng.normal(scale=0.3, size=(n_jobs, 3))
    dirn[on_deck] = np.column_stack([rng.normal(scale=0.1, size=(on_deck.sum(), 2)), np.ones(on_deck.sum())])
    kind = np.where(rng.random(n_jobs) < 0.3, ANY, CLOSEST)
    has = rng.random(n_jobs) < 0.3           # a hit already: tmax is its t
    tmax = np.where(has | (kind == ANY), rng.uniform(0.3, 1.2, n_jobs) * np.linalg.norm(aim - org, axis=1)
                    / np.linalg.norm(dirn, axis=1), np.inf)
    tmax = np.where(on_deck & (has | (kind == ANY)), rng.uniform(6.0, 13.0, n_jobs), tmax)
    tmin = np.where(rng.random(n_jobs) < 0.2, rng.uniform(0.0, 0.3, n_jobs), 0.0)
    rays = make_rays(org, dirn, tmin, tmax, kind, fmt)
    h = _Hits(SimpleNamespace(tris=tris), rays, Numerics(fmt, tri_test=tri_test), {"tri_tests": 0, "ist_jobs": 0})
    h.has[:] = has
    _, found = h.run(np.arange(n_jobs), start, count)
    res = [(bool(f), int(h.idx[j]) if f else NULL,
            int(fp.encode(h.t[j], fmt)) if f else int(fp.encode(np.inf, fmt)),
            int(fp.encode(h.u[j], fmt)) if f else 0, int(fp.encode(h.v[j], fmt)) if f else 0)
           for j, f in enumerate(found)]
    tf = {f"v{v}_{c}": tris[:, v, i] for v in range(3) for i, c in enumerate("xyz")}
    tf["prim_id"] = np.arange(n_ext)
    recs = encode_records(layout.TRIANGLE, n_ext, tf, fmt)
    return dict(rays=rays, has=has, start=start, count=count), recs, res


def pack_job(fmt, j: int, d: dict) -> int:
    w = fmt.width
    jr = buses.field_layout(buses.JRAY, W=w)
    jl = buses.field_layout(buses.JLIST, W=w)
    job = buses.field_layout(buses.JOB, W=w)
    r = d["rays"]

    def vec(a):
        codes = fp.encode(a, fmt)
        return sum(int(c) << (i * w) for i, c in enumerate(codes))

    f = {"org": vec(r.org[j]), "dir": vec(r.dir[j]), "shear": vec(r.shear[j]),
         "k": sum(int(v) << (2 * i) for i, v in enumerate(r.k[j])),
         "tmin": int(fp.encode(r.tmin[j], fmt)), "tmax": int(fp.encode(r.tmax[j], fmt)),
         "has": int(d["has"][j]), "any": int(r.kind[j] == ANY)}
    ray = sum(v << jr[k][0] for k, v in f.items())
    lst = (int(d["start"][j]) << jl["first"][0]) | (int(d["count"][j]) << jl["count"][0])
    bits = (ray << job["ray"][0]) | (lst << job["list"][0])
    return bits | ((j % (1 << TAG_W)) << buses.bits(buses.JOB, W=w))


def lane_of(first: int, lanes: int, shift: int) -> int:
    """The lane tni_ist deals a job to: the XOR of the LANE_W-bit digits of its
    first primitive's block number (blocks of 2^LANE_SHIFT primitives)."""
    if lanes == 1:
        return 0
    lw = lanes.bit_length() - 1
    blk, lane = first >> shift, 0
    while blk:
        lane ^= blk & (lanes - 1)
        blk >>= lw
    return lane


@cocotb.test()
async def ist(dut):
    fmt = fp.Format(int(os.environ["EXP_W"]), int(os.environ["MAN_W"]))
    tri_test = WATERTIGHT if os.environ["TRI_TEST"] == "1" else MT
    n_jobs = int(os.environ.get("JOBS", "300"))
    lanes, shift = int(os.environ["LANES"]), int(os.environ["LANE_SHIFT"])
    rng = np.random.default_rng([SEED, 21])
    prng = random.Random(SEED)
    d, recs, want = jobs_and_model(fmt, tri_test, rng, n_jobs, os.environ.get("BIG", "1") == "1")
    xb = buses.field_layout(buses.RES, W=fmt.width)
    res_bits = buses.bits(buses.RES, W=fmt.width)
    lane = [lane_of(int(s), lanes, shift) for s in d["start"]]
    # per lane: its jobs' triangles in job order, each job's last one marked
    expect_tris = [[(TRI_BASE + (s + i) * layout.TRIANGLE.bytes, int(i == c - 1))
                    for j, (s, c) in enumerate(zip(d["start"], d["count"])) if lane[j] == ln for i in range(c)]
                   for ln in range(lanes)]
    dut.cfg_tri_base.value = TRI_BASE
    await reset(dut, zero=("s_job_valid", "tri_req_ready", "tri_rsp_valid", "m_res_ready", "s_job",
                           "tri_rsp_data", "tri_rsp_user"), after=0)
    sent = got = cycle = 0
    n_req = [0] * lanes
    offered = False
    # per lane: (cycle it may answer, triangle, last), in order
    mem: list[list[tuple[int, int, int]]] = [[] for _ in range(lanes)]
    outstanding: list[int] = []              # jobs sent and not answered, in order
    rules = {n: RuleCheck(n) for n in [f"tri_req{ln}" for ln in range(lanes)] + ["m_res"]}
    total = int(d["count"].sum())
    while got < n_jobs:
        await FallingEdge(dut.clk)
        cycle += 1
        assert cycle < 4 * total + 100 * n_jobs + 1000, f"stuck: {got} of {n_jobs} results after {cycle} cycles"
        if not offered and sent < n_jobs and prng.random() >= 0.3:
            offered = True
            dut.s_job.value = pack_job(fmt, sent, d)
        dut.s_job_valid.value = int(offered)
        qready = [prng.random() >= 0.2 for _ in range(lanes)]
        dut.tri_req_ready.value = sum(int(r) << ln for ln, r in enumerate(qready))
        rready = prng.random() >= 0.2
        dut.m_res_ready.value = int(rready)
        answer = [bool(m) and m[0][0] <= cycle for m in mem]
        dut.tri_rsp_valid.value = sum(int(a) << ln for ln, a in enumerate(answer))
        dut.tri_rsp_data.value = sum(int.from_bytes(recs[m[0][1]].tobytes(), "little") << (512 * ln)
                                     for ln, m in enumerate(mem) if answer[ln])
        dut.tri_rsp_user.value = sum(m[0][2] << ln for ln, m in enumerate(mem) if answer[ln])
        await ReadOnly()
        if offered and dut.s_job_ready.value == 1:
            outstanding.append(sent)
            sent += 1
            offered = False
        qvs = int(dut.tri_req_valid.value)
        # (a lane's request bits may be undefined while it is not valid: read the valid ones)
        qaddr, quser = str(dut.tri_req_addr.value), str(dut.tri_req_user.value)
        for ln in range(lanes):
            qv = bool(qvs >> ln & 1)
            req = (int(qaddr[len(qaddr) - 32 * (ln + 1):len(qaddr) - 32 * ln], 2),
                   int(quser[len(quser) - 1 - ln])) if qv else None
            rules[f"tri_req{ln}"].sample(cycle, qv, qready[ln], req)
            if qv and qready[ln]:
                k = n_req[ln]
                assert k < len(expect_tris[ln]) and req == expect_tris[ln][k], \
                    f"cycle {cycle}: lane {ln} triangle request {k} {req}, want {expect_tris[ln][k:k + 1]}"
                n_req[ln] += 1
                tri = (req[0] - TRI_BASE) // layout.TRIANGLE.bytes
                m = mem[ln]
                m.append((max(cycle + prng.randint(1, 12), m[-1][0] if m else 0), tri, req[1]))
        rsp_ready = int(dut.tri_rsp_ready.value)
        for ln in range(lanes):
            if answer[ln] and rsp_ready >> ln & 1:
                mem[ln].pop(0)
        rv = dut.m_res_valid.value == 1
        r = int(dut.m_res.value) if rv else None
        rules["m_res"].sample(cycle, rv, rready, r)
        if rv and rready:
            tag = r >> res_bits
            f = lambda k: (r >> xb[k][0]) & ((1 << xb[k][1]) - 1)   # noqa: E731
            out = (bool(f("found")), f("prim"), f("t"), f("u"), f("v"))
            # the oldest job of that tag (fewer than 2^TAG_W jobs are in flight); in
            # its lane, results leave in the lane's job order
            js = [j for j in outstanding if j % (1 << TAG_W) == tag]
            assert js, f"result {got}: tag {tag} of no job in flight"
            j = js[0]
            first_of_lane = next(k for k in outstanding if lane[k] == lane[j])
            assert j == first_of_lane, f"result of job {j} (lane {lane[j]}) before job {first_of_lane}'s"
            assert out == want[j], (f"job {j} (start {d['start'][j]}, count {d['count'][j]}, "
                                    f"has {d['has'][j]}, any {d['rays'].kind[j] == ANY}): "
                                    f"RTL {out}, model {want[j]}")
            outstanding.remove(j)
            got += 1
    for rule in rules.values():
        rule.check()
    assert n_req == [len(e) for e in expect_tris]
    tests, jobs = int(dut.cnt_tests.value), int(dut.cnt_jobs.value)
    hits = sum(w[0] for w in want)
    dut._log.info(f"{n_jobs} jobs ({total} triangles, largest {int(d['count'].max())}) over {lanes} lane(s) "
                  f"({', '.join(str(lane.count(ln)) for ln in range(lanes))} jobs), {hits} found, "
                  f"{cycle} cycles; {tests} tests, {jobs} jobs counted")
    assert (tests, jobs) == (total, n_jobs)


@cocotb.test()
async def zero_count(dut):
    """A job of zero triangles: the RTL's check must stop the simulation."""
    await reset(dut, zero=("s_job_valid", "tri_req_ready", "tri_rsp_valid"), after=0)
    dut.m_res_ready.value = 1
    await FallingEdge(dut.clk)
    dut.s_job.value = 0          # count 0
    dut.s_job_valid.value = 1
    for _ in range(5):
        await RisingEdge(dut.clk)


LANE_SHIFT = 4     # blocks of 16 primitives: the jobs' lists spread over the lanes


def _run(fmt, tri_test, testcase, env=None, simulator="verilator", lanes=1):
    ist_stages = sim.ist_stages_default(tri_test == 1)
    params = {"EXP_W": fmt[0], "MAN_W": fmt[1], "TRI_TEST": tri_test, "TAG_W": TAG_W, "JOBQ": 8,
              "IST_STAGES": ist_stages, "LANES": lanes, "LANE_SHIFT": LANE_SHIFT}
    return sim.run(sim=simulator, toplevel="tni_ist", modules=sim.rtl_closure("tni_ist"),
                   test_module="tb.blocks.test_ist", parameters=params, testcase=testcase,
                   build_id=f"tni_ist-{fmt[0]}-{fmt[1]}-t{tri_test}-l{lanes}",
                   extra_env={"SEED": SEED, "EXP_W": fmt[0], "MAN_W": fmt[1], "TRI_TEST": tri_test,
                              "LANES": lanes, "LANE_SHIFT": LANE_SHIFT, **(env or {})})


@sim.each_simulator()
@pytest.mark.parametrize("fmt, tri_test, lanes", [((8, 23), 0, 1), ((5, 10), 1, 1), ((8, 23), 0, 2),
                                                  ((5, 10), 1, 4)],
                         ids=["mt-8-23", "wt-5-10", "mt-8-23-lanes2", "wt-5-10-lanes4"])
def test_ist(fmt, tri_test, lanes, simulator):
    # the job of the most triangles a TRV sends (131,070) under Verilator only: Icarus
    # takes minutes for it
    _run(fmt, tri_test, "ist", env={"BIG": int(fmt == (8, 23) and simulator == "verilator")},
         simulator=simulator, lanes=lanes)


@pytest.mark.skipif(not sim.have("verilator") or os.environ.get("TNI_CHECKS") == "0",
                    reason="needs Verilator with the RTL's checks")
def test_zero_count_job_stops():
    with pytest.raises((SystemExit, RuntimeError)):   # the simulator stops with an error
        _run((8, 23), 0, "zero_count")
    log = max(sim.BUILD.glob("tni_ist-8-23-t0-l1-verilator*/sim.log"), key=lambda f: f.stat().st_mtime)
    text = log.read_text(errors="replace")
    assert "Assertion failed" in text and "tni_ist" in text, text[-2000:]
