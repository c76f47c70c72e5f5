# SPDX-License-Identifier: MIT
"""FP stream units (rtl/fp) bit-exact against model/fp.py.

cocotb tests run inside the simulator; the pytest functions at the bottom build
each unit for each format and simulator with cocotb's runner.  Vectors: random
bit patterns over the whole encoding space (NaN, inf, subnormal encodings
included), near-equal operand pairs, and every pair of corner values; every
rounding mode.  N (vectors) and SEED come from the environment.
"""
from __future__ import annotations

import os

import cocotb
import numpy as np
import pytest

from model import fp
from model.fp import Format
from tb.common import sim
from tb.common.stream import FORMATS, SEED, VECTORS, reset, stream

UNITS = {
    "tni_fp_add": ("a", "b", "sub", "rm"),
    "tni_fp_mul": ("a", "b", "rm"),
    "tni_fp_rcp": ("x",),
    "tni_fp_minmax": ("a", "b"),
    "tni_fp_step": ("x",),
    "tni_fp_cvt": ("x", "rm"),
}
# conversions: input format -> output format (the TRV's triangle -> box tmax, and
# a widening); the pytest side runs each pair
CVT_PAIRS = [((8, 23), (8, 15)), ((8, 23), (5, 10)), ((8, 15), (5, 10)), ((5, 10), (8, 23)),
             ((4, 3), (3, 2))]
OUTPUTS = {
    "tni_fp_minmax": ["m_min", "m_max", "m_lt", "m_le"],
}
STEP_K = -2


def corner_bits(fmt: Format) -> np.ndarray:
    emax = (1 << fmt.exp_w) - 1
    m = fmt.man_w
    vals = []
    for e in (0, 1, 2, fmt.bias, emax - 1, emax):
        for f in (0, 1, (1 << m) - 1, 1 << (m - 1)):
            vals.append((e << m) | f)
    vals = np.array(vals, dtype=np.uint64)
    return np.concatenate([vals, vals | np.uint64(1 << (fmt.width - 1))])


def operands(fmt: Format, n: int, rng, exhaustive: bool = False):
    if exhaustive:
        v = np.arange(1 << fmt.width, dtype=np.uint64)
        a, b = np.meshgrid(v, v)
        return a.ravel(), b.ravel()
    a = rng.integers(0, 1 << fmt.width, n, dtype=np.uint64)
    b = rng.integers(0, 1 << fmt.width, n, dtype=np.uint64)
    # near-equal magnitudes (cancellation, ties) for a third of them
    k = n // 3
    delta = rng.integers(-4, 5, k).astype(np.int64)
    b[:k] = (a[:k].astype(np.int64) + delta).clip(0, (1 << fmt.width) - 1).astype(np.uint64)
    flip = rng.random(k) < 0.5
    b[:k] ^= np.where(flip, np.uint64(1 << (fmt.width - 1)), np.uint64(0))
    c = corner_bits(fmt)
    ca, cb = np.meshgrid(c, c)
    return np.concatenate([ca.ravel(), a])[:max(n, len(c) ** 2)], \
        np.concatenate([cb.ravel(), b])[:max(n, len(c) ** 2)]


def expected(unit: str, fmt: Format, a, b, sub, rm):
    va, vb = fp.decode(a, fmt), fp.decode(b, fmt)
    enc = lambda x: fp.encode(x, fmt).astype(np.uint64)  # noqa: E731
    if unit == "tni_fp_add":
        out = np.empty(len(a), dtype=np.uint64)
        for mode in range(4):
            m = rm == mode
            out[m] = enc(fp.add(va[m], np.where(sub[m] == 1, -vb[m], vb[m]), fmt, mode))
        return [out]
    if unit == "tni_fp_mul":
        out = np.empty(len(a), dtype=np.uint64)
        for mode in range(4):
            m = rm == mode
            out[m] = enc(fp.mul(va[m], vb[m], fmt, mode))
        return [out]
    if unit == "tni_fp_rcp":
        return [enc(fp.rcp(va, fmt))]
    if unit == "tni_fp_step":
        return [enc(fp.step_ulps(va, STEP_K, fmt))]
    if unit == "tni_fp_cvt":
        ofmt = Format(int(os.environ["OUT_EXP_W"]), int(os.environ["OUT_MAN_W"]))
        out = np.empty(len(a), dtype=np.uint64)
        for mode in range(4):
            m = rm == mode
            out[m] = fp.encode(fp.quantize(va[m], ofmt, mode), ofmt).astype(np.uint64)
        return [out]
    if unit == "tni_fp_minmax":
        return [enc(fp.min_num(va, vb)), enc(fp.max_num(va, vb)),
                (va < vb).astype(np.uint64), (va <= vb).astype(np.uint64)]
    raise ValueError(unit)


@cocotb.test()
async def run_vectors(dut):
    unit = os.environ["UNIT"]
    fmt = Format(int(os.environ["EXP_W"]), int(os.environ["MAN_W"]))
    n = int(os.environ.get("N", "10000"))
    idle = float(os.environ.get("IDLE", "0.2"))
    stall = float(os.environ.get("STALL", "0.2"))
    exhaustive = os.environ.get("EXHAUSTIVE", "0") == "1"
    rng = np.random.default_rng([SEED, fmt.exp_w, fmt.man_w, len(unit)])
    a, b = operands(fmt, n, rng, exhaustive)
    if os.environ.get("EXHAUSTIVE_1D") == "1":     # every pattern of one operand, every mode
        a = np.tile(np.arange(1 << fmt.width, dtype=np.uint64), 4)
        b = a
        rm = np.repeat(np.arange(4, dtype=np.uint64), 1 << fmt.width)
    elif exhaustive:
        a, b = np.tile(a, 4), np.tile(b, 4)
        rm = np.repeat(np.arange(4, dtype=np.uint64), len(a) // 4)
    else:
        rm = rng.integers(0, 4, len(a), dtype=np.uint64)
    sub = rng.integers(0, 2, len(a), dtype=np.uint64)
    fields = {"a": a, "b": b, "sub": sub, "rm": rm, "x": a}
    names = UNITS[unit]
    cols = {f"s_{k}": fields[k].tolist() for k in names}
    inputs = [dict(zip(cols, vals)) for vals in zip(*cols.values())]
    want = expected(unit, fmt, a, b, sub, rm)
    outs = OUTPUTS.get(unit, ["m_y"])
    dut._log.info(f"{unit} {fmt.name}: {len(inputs)} vectors, seed {SEED}, idle {idle}, stall {stall}")
    await reset(dut)
    got, stats = await stream(dut, inputs, outs, idle, stall)
    got = np.array(got, dtype=np.uint64).reshape(len(inputs), len(outs))
    for j, name in enumerate(outs):
        bad = np.nonzero(got[:, j] != want[j])[0]
        if len(bad):
            i = bad[0]
            raise AssertionError(
                f"{unit} {fmt.name} {name}: {len(bad)} of {len(inputs)} differ; first at vector {i}: "
                f"inputs {inputs[i]} expected 0x{int(want[j][i]):x} got 0x{int(got[i, j]):x} "
                f"(seed {SEED})")
    if idle == 0 and stall == 0:
        # full throughput: one accepted input per cycle from the first to the last
        assert stats["accept_span"] == len(inputs), stats
    dut._log.info(f"{unit}: {len(inputs)} vectors bit-exact in {stats['cycles']} cycles")


# ------------------------------------------------------------------ pytest side

SIMS = [s for s in ("icarus", "verilator") if sim.have(s)]
N_BY_SIM = VECTORS


def _run(simulator, unit, exp_w, man_w, n, stages=2, out=None, **env):
    params = {"EXP_W": exp_w, "MAN_W": man_w, "STAGES": stages}
    if unit == "tni_fp_step":
        params["K"] = STEP_K
    tag = ""
    if out:
        params |= {"OUT_EXP_W": out[0], "OUT_MAN_W": out[1]}
        env |= {"OUT_EXP_W": out[0], "OUT_MAN_W": out[1]}
        tag = f"-to-{out[0]}-{out[1]}"
    sim.run(sim=simulator, toplevel=unit, modules=sim.rtl_closure(unit),
            test_module="tb.fp.test_fp_units", parameters=params,
            build_id=f"{unit}-{exp_w}-{man_w}{tag}-s{stages}",
            extra_env={"UNIT": unit, "EXP_W": exp_w, "MAN_W": man_w, "N": n, "SEED": SEED, **env})


@pytest.mark.parametrize("simulator", SIMS)
@pytest.mark.parametrize("fmt", FORMATS, ids=lambda f: f"{f[0]}-{f[1]}")
@pytest.mark.parametrize("unit", sorted(set(UNITS) - {"tni_fp_cvt"}))
def test_fp_unit_random(unit, fmt, simulator):
    _run(simulator, unit, *fmt, N_BY_SIM[simulator])


@pytest.mark.parametrize("simulator", SIMS)
@pytest.mark.parametrize("pair", CVT_PAIRS, ids=lambda p: f"{p[0][0]}-{p[0][1]}-to-{p[1][0]}-{p[1][1]}")
def test_fp_cvt(pair, simulator):
    """Every rounding mode, random patterns and the corners of the input format
    (8 bits: every pattern), against model/fp.py's quantize."""
    (ie, im), out = pair
    exhaustive = ie + im + 1 <= 8
    _run(simulator, "tni_fp_cvt", ie, im, 0 if exhaustive else N_BY_SIM[simulator], stages=1,
         out=out, EXHAUSTIVE_1D=int(exhaustive))


@pytest.mark.parametrize("simulator", SIMS)
@pytest.mark.parametrize("unit", sorted(UNITS))
def test_fp_unit_full_throughput(unit, simulator):
    _run(simulator, unit, 8, 23, 2000, stages=3, out=(5, 10) if unit == "tni_fp_cvt" else None,
         IDLE=0, STALL=0)


def test_fp_rcp_every_cut():
    """A register after every quotient bit of the reciprocal (tni_fpc_rcp CUTS)."""
    simulator = "verilator" if "verilator" in SIMS else SIMS[0]
    _run(simulator, "tni_fp_rcp", 8, 23, N_BY_SIM[simulator] // 4, stages=26)


# one 8-bit format per unit in make test, both in make test-long (TNI_ALL_FORMATS=1)
EXHAUSTIVE = [("tni_fp_add", (5, 2)), ("tni_fp_mul", (4, 3))]
if os.environ.get("TNI_ALL_FORMATS") == "1":
    EXHAUSTIVE += [("tni_fp_add", (4, 3)), ("tni_fp_mul", (5, 2))]


@pytest.mark.parametrize("unit, fmt", EXHAUSTIVE, ids=lambda v: v if isinstance(v, str) else f"{v[0]}-{v[1]}")
def test_fp_exhaustive_small_format(unit, fmt):
    """Every operand pair of an 8-bit format, every rounding mode (Verilator), with
    the register inside the core (STAGES 2): every field crosses it."""
    simulator = "verilator" if "verilator" in SIMS else SIMS[0]
    _run(simulator, unit, *fmt, 0, stages=2, EXHAUSTIVE=1, IDLE=0.05, STALL=0.05)
