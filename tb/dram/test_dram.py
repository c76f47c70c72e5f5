# SPDX-License-Identifier: MIT
"""The benches' DRAM models (tb/hdl/tb_dram.v) on their own bench: the LPDDR
model cycle for cycle against its Python statement (tb/tni/dram.py simulate)
under both simulators, its preset's peak bandwidth, its idle row-hit, empty and
row-miss latencies, refresh, and the fixed model's bandwidth and latency; then
a frame through the whole T&I unit on the LPDDR model."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from model import bvh, procedural
from model.rays import make_rays
from tb.common import sim
from tb.tni import dram
from tb.tni.host import RtlConfig, run_rays

LPDDR3 = dram.PRESETS["lpddr3"]
SEED = 20261218


def expected_responses(r: dict, mem: dram.Lpddr, addr) -> np.ndarray:
    """The cycle each response leaves the bench by the Python model: its data
    ready, in request order, one a cycle."""
    ready = dram.simulate(np.asarray(addr), r["accept"], mem, r["unit_ps"])["ready"]
    out, prev = np.zeros(len(ready), np.int64), -1
    for i, t in enumerate(ready.tolist()):
        prev = out[i] = max(t, prev + 1)
    return out


def mixed_requests(n: int, rng) -> tuple[np.ndarray, np.ndarray]:
    """Streams, random lines and rows revisited, with idle gaps (waits): every
    rule of the model (hits, empties, misses, tRRD/tFAW, refresh) comes up."""
    parts = [np.arange(n // 4) * 64,
             rng.integers(0, 1 << 24, n // 4) * 64,
             (rng.integers(0, 8, n // 4) << 15) + rng.integers(0, 64, n // 4) * 64,
             rng.integers(0, 1 << 12, n - 3 * (n // 4)) * 64 * 1024]
    addr = np.concatenate(parts) % (1 << 30)
    return addr, (rng.random(n) < 0.02).astype(np.int64)


@pytest.mark.parametrize("simulator", ["verilator", "icarus"])
def test_lpddr_model_matches_its_python_statement(simulator, tmp_path):
    if not sim.have(simulator):
        pytest.skip(f"{simulator} not available")
    n = 40000 if simulator == "verilator" else 3000
    addr, wait = mixed_requests(n, np.random.default_rng(SEED))
    r = dram.run_requests(addr, wait, LPDDR3, tmp_path, sim_name=simulator)
    want = expected_responses(r, LPDDR3, addr)
    bad = np.nonzero(want != r["response"])[0]
    assert not len(bad), f"{len(bad)} of {n} responses differ; first request {bad[0]}: " \
                         f"cycle {r['response'][bad[0]]}, the model's {want[bad[0]]}"
    m = dram.simulate(addr, r["accept"], LPDDR3, r["unit_ps"])
    for k in ("row_hits", "row_misses", "row_empties", "refresh_waits", "bus_ps"):
        assert r[k] == m[k], k
    assert r["row_hits"] + r["row_misses"] + r["row_empties"] == r["lines"] == n
    assert min(r["row_hits"], r["row_misses"], r["row_empties"]) > 0
    assert r["refresh_waits"] > 0 or simulator == "icarus"


def test_lpddr3_streams_at_its_peak_bandwidth(tmp_path):
    """Sequential lines: the preset's 16 GB/s within 2% without refresh; with it, the
    refreshes' share of the time lost (tRFC / tREFI, 3.3%) and at most that plus a
    row's reopening after each (tRCD, RL and a burst: 4.4%)."""
    n = 50000
    bw = {}
    for name, mem in (("refresh", LPDDR3), ("none", replace(LPDDR3, trefi_ns=0.0))):
        r = dram.run_requests(np.arange(n) * 64, np.zeros(n), mem, tmp_path / name)
        ns = (r["response"][-1] - r["accept"][0] + 1) * r["unit_ps"] / 1000
        bw[name] = n * 64 / ns
        assert r["row_hits"] > 0.97 * n
    assert LPDDR3.peak_bytes_per_ns() == 16.0
    assert bw["none"] == pytest.approx(16.0, rel=0.02)
    t = LPDDR3.timings_ps()
    lost = 1 - bw["refresh"] / bw["none"]
    assert t["trfc"] / t["trefi"] <= lost <= (t["trfc"] + t["trcd"] + t["rl"] + t["burst"]) / t["trefi"]


def test_lpddr3_idle_latencies(tmp_path):
    """One request at a time: an empty bank, a row hit, a row miss (the same bank,
    another row), each its stated latency (tRCD + RL + the burst; RL + burst;
    tRP + tRCD + RL + burst), whole unit cycles."""
    bank_row = LPDDR3.row_bytes * LPDDR3.channels * LPDDR3.banks     # the next row of bank 0
    addr = np.array([0, 128, bank_row, bank_row + 256])
    r = dram.run_requests(addr, np.ones(4), LPDDR3, tmp_path)
    got = (r["response"] - r["accept"]).tolist()
    lat = LPDDR3.latencies_ns()
    cyc = {k: int(np.ceil(v * 1000 / r["unit_ps"])) for k, v in lat.items()}
    assert got == [cyc["row_empty"], cyc["row_hit"], cyc["row_miss"], cyc["row_hit"]]
    assert lat == {"row_hit": 24.0, "row_empty": 42.0, "row_miss": 60.0}
    assert (r["row_empties"], r["row_hits"], r["row_misses"]) == (1, 2, 1)


def test_refresh_closes_rows_and_delays_requests(tmp_path):
    """A row hit chain across refreshes: each refresh turns the next access into
    an empty bank, and a request inside a refresh waits for its end."""
    n = 4000
    addr = np.zeros(n, np.int64)            # one line again and again, one at a time
    on = dram.run_requests(addr, np.ones(n), LPDDR3, tmp_path / "on")
    off = dram.run_requests(addr, np.ones(n), replace(LPDDR3, trefi_ns=0.0), tmp_path / "off")
    refreshes = int(on["accept"][-1] * on["unit_ps"] // round(LPDDR3.trefi_ns * 1000))   # those before the last
    assert refreshes >= 10 and off["row_empties"] == 1 and off["refresh_waits"] == 0
    assert on["row_empties"] == 1 + refreshes and on["refresh_waits"] > 0
    assert on["response"][-1] > off["response"][-1]


def test_fixed_model_bandwidth_and_latency(tmp_path):
    """The default model: 16 B a cycle streaming, 4 + 50 cycles to an idle request."""
    n = 2000
    r = dram.run_requests(np.arange(n) * 64, np.zeros(n), None, tmp_path / "s")
    assert n * 64 / (r["response"][-1] - r["accept"][0] + 1) == pytest.approx(16.0, rel=0.01)
    one = dram.run_requests(np.array([0, 64]), np.ones(2), None, tmp_path / "l")
    assert (one["response"] - one["accept"]).tolist() == [54, 54]
    assert one["row_hits"] == one["row_misses"] == one["row_empties"] == 0


def test_bad_dram_settings_say_what_is_wrong():
    with pytest.raises(ValueError, match=r"DRAM='ddr9': expected one of fixed, lpddr3"):
        RtlConfig(dram="ddr9").check()
    with pytest.raises(ValueError, match=r"DRAM channels=3: must be a power of two"):
        replace(LPDDR3, channels=3).check()
    with pytest.raises(ValueError, match=r"row_bytes=100"):
        replace(LPDDR3, row_bytes=100).check()


@pytest.mark.skipif(not sim.have("verilator"), reason="verilator not available")
def test_frame_through_the_unit_on_lpddr3(tmp_path):
    """The whole T&I unit on the LPDDR3 model: every hit and step as the model's,
    every ray once; the model's counters add up to the lines the unit read."""
    tris = procedural.random_tris(seed=3, n=1500, spread=8.0, size=0.6)[0]
    scene = bvh.build_scene(tris)
    rng = np.random.default_rng(SEED)
    rays = make_rays(rng.uniform(-10, 10, (3000, 3)), rng.normal(size=(3000, 3)))
    got = {}
    for name in ("fixed", "lpddr3"):
        r = run_rays(scene, rays, RtlConfig(dram=name), tmp_path / name)
        assert r.mismatches == 0 and r.trace_checked, r.first_mismatches
        got[name] = r
    d = got["lpddr3"].dram
    assert d["row_hits"] + d["row_misses"] + d["row_empties"] == got["lpddr3"].dram_bytes // 64 > 0
    assert got["fixed"].dram["row_hits"] == 0
    # the same rays, the same work; only the memory's timing differs
    assert got["lpddr3"].counters["tri_tests"] == got["fixed"].counters["tri_tests"]
    assert got["lpddr3"].cycles != got["fixed"].cycles
