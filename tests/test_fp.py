# SPDX-License-Identifier: MIT
"""model.fp against exact rational arithmetic (fractions.Fraction)."""
from __future__ import annotations

import math
import os
from fractions import Fraction

import numpy as np
import pytest

from model import fp
from model.fp import FP32, RDN, RNE, RTZ, RUP, Format

SEED = int(os.environ.get("SEED", "1"))
FORMATS = [Format(8, 23), Format(8, 15), Format(5, 10), Format(4, 3)]
MODES = [RNE, RTZ, RDN, RUP]


def ref_round(q: Fraction, neg_zero: bool, fmt: Format, mode: int) -> float:
    """Exact rounding of a rational to fmt, with the rules in model/fp.py."""
    if q == 0:
        return -0.0 if neg_zero else 0.0
    neg = q < 0
    a = -q if neg else q
    e = a.numerator.bit_length() - a.denominator.bit_length()
    if Fraction(2) ** e > a:
        e -= 1
    if Fraction(2) ** (e + 1) <= a:
        e += 1
    scale = Fraction(2) ** (e - fmt.man_w)
    m = a / scale
    n = math.floor(m)
    rem = m - n
    away = {RTZ: False, RDN: neg, RUP: not neg}.get(mode)
    if mode == RNE:
        if rem > Fraction(1, 2) or (rem == Fraction(1, 2) and n % 2 == 1):
            n += 1
    elif away and rem > 0:
        n += 1
    v = Fraction(n) * scale
    if v < Fraction(2) ** fmt.emin:
        return -0.0 if neg else 0.0
    if v > Fraction(fmt.max_finite):
        if mode == RNE or (mode == RDN and neg) or (mode == RUP and not neg):
            big = math.inf
        else:
            big = fmt.max_finite
        return -big if neg else big
    f = float(v)
    return -f if neg else f


def ref_op(op: str, a: float, b: float, fmt: Format, mode: int) -> float:
    if not (math.isfinite(a) and math.isfinite(b)):
        with np.errstate(all="ignore"):
            r = {"add": np.add, "sub": np.subtract, "mul": np.multiply, "div": np.divide}[op](
                np.float64(a), np.float64(b))
        return float(r)
    if op == "div" and b == 0:
        if a == 0:
            return math.nan
        return math.copysign(math.inf, a) * math.copysign(1.0, b)
    fa, fb = Fraction(a), Fraction(b)
    if op == "add" or op == "sub":
        bb = fb if op == "add" else -fb
        sb = math.copysign(1.0, b) if op == "add" else -math.copysign(1.0, b)
        q = fa + bb
        sa = math.copysign(1.0, a)
        if q == 0:
            if a == 0 and b == 0:
                both_neg = sa < 0 and sb < 0
                both_pos = sa > 0 and sb > 0
                nz = both_neg or (mode == RDN and not both_pos)
            else:
                nz = mode == RDN
            return ref_round(q, nz, fmt, mode)
        return ref_round(q, False, fmt, mode)
    if op == "mul":
        q = fa * fb
        nz = (math.copysign(1.0, a) * math.copysign(1.0, b)) < 0
        return ref_round(q, nz, fmt, mode)
    q = fa / fb
    nz = (math.copysign(1.0, a) * math.copysign(1.0, b)) < 0
    return ref_round(q, nz, fmt, mode)


def corner_values(fmt: Format) -> list[float]:
    mn, mx = fmt.min_normal, fmt.max_finite
    ulp1 = 2.0 ** -fmt.man_w
    vals = [0.0, 1.0, 1.0 + ulp1, 2.0 - ulp1, 1.5, mn, mn * (1 + ulp1), 2 * mn, mx,
            mx / 2, mx * (1 - ulp1) if fmt.man_w > 1 else mx / 2, math.inf, math.nan, 3.0,
            1.0 / 3.0, mn * 1.5]
    out = []
    for v in vals:
        out += [v, -v]
    return [float(x) for x in fp.quantize(np.array(out), fmt)]


def random_values(fmt: Format, n: int, rng) -> np.ndarray:
    bits = rng.integers(0, 1 << fmt.width, size=n, dtype=np.uint64)
    v = fp.decode(bits, fmt)
    # bias half of them towards cancellation: b close to a
    return v


def same(x: float, y: float) -> bool:
    if math.isnan(x) or math.isnan(y):
        return math.isnan(x) and math.isnan(y)
    return x == y and math.copysign(1.0, x) == math.copysign(1.0, y)


def check(op: str, a: np.ndarray, b: np.ndarray, fmt: Format, mode: int):
    got = getattr(fp, op)(a, b, fmt, mode)
    bad = []
    for x, y, g in zip(a.tolist(), b.tolist(), got.tolist()):
        want = ref_op(op, x, y, fmt, mode)
        if not same(g, want):
            bad.append((x, y, g, want))
    assert not bad, (f"{op} {fmt.name} mode {mode}: {len(bad)} of {len(a)} differ; first: "
                     f"a={bad[0][0]!r} b={bad[0][1]!r} got={bad[0][2]!r} want={bad[0][3]!r}")


OP_MODES = [(op, m) for op in ("add", "sub", "mul") for m in MODES] + [("div", RNE)]


@pytest.mark.parametrize("fmt", FORMATS, ids=lambda f: f.name)
@pytest.mark.parametrize("op,mode", OP_MODES, ids=[f"{o}-{m}" for o, m in OP_MODES])
def test_random_and_corner(op, mode, fmt):
    rng = np.random.default_rng([SEED, fmt.exp_w, fmt.man_w, mode, len(op)])
    n = 1500
    a = random_values(fmt, n, rng)
    b = random_values(fmt, n, rng)
    # cancellation / near-equal operands and same-binade pairs
    near = fp.quantize(a[: n // 3] * (1 + rng.normal(0, 4 * fmt.eps, n // 3)), fmt)
    b[: n // 3] = -near if op == "add" else near
    c = np.array(corner_values(fmt))
    ca, cb = np.meshgrid(c, c)
    check(op, np.concatenate([a, ca.ravel()]), np.concatenate([b, cb.ravel()]), fmt, mode)


@pytest.mark.parametrize("fmt", [Format(4, 3), Format(5, 2)], ids=lambda f: f.name)
@pytest.mark.parametrize("op", ["add", "mul"])
def test_exhaustive_small_format(op, fmt):
    """Every pair of operands of a small format, in every rounding mode."""
    v = fp.decode(np.arange(1 << fmt.width, dtype=np.uint64), fmt)
    a, b = np.meshgrid(v, v)
    for mode in MODES:
        check(op, a.ravel(), b.ravel(), fmt, mode)


@pytest.mark.parametrize("fmt", FORMATS, ids=lambda f: f.name)
def test_encode_decode_roundtrip(fmt):
    bits = np.arange(1 << min(fmt.width, 16), dtype=np.uint64)
    if fmt.width > 16:
        rng = np.random.default_rng(SEED)
        bits = rng.integers(0, 1 << fmt.width, 200000, dtype=np.uint64)
    v = fp.decode(bits, fmt)
    back = fp.encode(v, fmt).astype(np.uint64)
    e = (bits >> np.uint64(fmt.man_w)) & np.uint64((1 << fmt.exp_w) - 1)
    frac = bits & np.uint64((1 << fmt.man_w) - 1)
    normal = (e != 0) & (e != (1 << fmt.exp_w) - 1)
    inf = (e == (1 << fmt.exp_w) - 1) & (frac == 0)
    assert np.array_equal(back[normal | inf], bits[normal | inf])
    sub = (e == 0)
    # DAZ: subnormals decode to signed zero
    assert np.all(v[sub] == 0)
    signs = (bits[sub] >> np.uint64(fmt.width - 1)) == 1
    assert np.array_equal(np.signbit(v[sub]), signs)
    nan = (e == (1 << fmt.exp_w) - 1) & (frac != 0)
    assert np.all(np.isnan(v[nan]))
    assert np.all(back[nan] == ((1 << fmt.exp_w) - 1) << fmt.man_w | (1 << (fmt.man_w - 1)))


def test_min_max_nan_and_ties():
    a = np.array([np.nan, 1.0, -0.0, 0.0, 2.0, np.nan])
    b = np.array([1.0, np.nan, 0.0, -0.0, 3.0, np.nan])
    mx = fp.max_num(a, b)
    mn = fp.min_num(a, b)
    assert mx[0] == 1.0 and mx[1] == 1.0 and mx[4] == 3.0 and np.isnan(mx[5])
    assert mn[0] == 1.0 and mn[1] == 1.0 and mn[4] == 2.0
    # ties return the first operand
    assert np.signbit(mx[2]) and not np.signbit(mx[3])
    assert np.signbit(mn[2]) and not np.signbit(mn[3])


def test_format_validation():
    with pytest.raises(ValueError, match="EXP_W"):
        Format(11, 20)
    with pytest.raises(ValueError, match="MAN_W"):
        Format(8, 30)
    with pytest.raises(ValueError, match="EXP_W/MAN_W"):
        Format.parse("fp32")
    assert Format.parse("5/10") == Format(5, 10)


def test_fp32_matches_numpy_float32_for_normal_results():
    """Sanity anchor: RNE 8/23 equals IEEE binary32 wherever no subnormal is involved."""
    rng = np.random.default_rng(SEED)
    a = rng.standard_normal(100000).astype(np.float32).astype(np.float64)
    b = rng.standard_normal(100000).astype(np.float32).astype(np.float64)
    for op, nop in [("add", np.add), ("mul", np.multiply), ("div", np.divide)]:
        got = getattr(fp, op)(a, b)
        want = nop(a.astype(np.float32), b.astype(np.float32)).astype(np.float64)
        assert np.array_equal(got, want), op


@pytest.mark.parametrize("mode", MODES, ids=["rne", "rtz", "rdn", "rup"])
def test_fp32_fast_path_equals_generic(mode):
    """The 8/23 fast path (hardware float32 conversion) equals the generic rounder,
    including results near the FTZ threshold and the overflow threshold."""
    rng = np.random.default_rng([SEED, mode])
    n = 400000
    x = rng.standard_normal(n) * np.exp2(rng.integers(-140, 140, n))
    near_tiny = 2.0 ** -126 * (1 + rng.uniform(-2 ** -22, 2 ** -22, n // 8))
    near_big = fp.FP32.max_finite * (1 + rng.uniform(-2 ** -22, 2 ** -22, n // 8))
    x = np.concatenate([x, near_tiny, -near_tiny, near_big, -near_big, [0.0, -0.0, np.inf, np.nan]])
    with np.errstate(all="ignore"):
        err = rng.choice([-1.0, 0.0, 1.0], len(x)) * np.abs(x) * 2.0 ** -60
    for e in (None, err):
        fast = fp._round_core(x, e, fp.FP32, mode)
        gen = fp._round_generic(x, e, fp.FP32, mode)
        same_ = (fast == gen) | (np.isnan(fast) & np.isnan(gen))
        same_ &= np.signbit(fast) == np.signbit(gen)
        assert same_.all(), (x[~same_][:3], fast[~same_][:3], gen[~same_][:3])


@pytest.mark.parametrize("fmt", [FP32, Format(5, 10), Format(4, 3)], ids=lambda f: f.name)
def test_step_ulps(fmt):
    """step_ulps walks the ordered list of format values (zero counted once)."""
    bits = np.arange(1 << min(fmt.width, 16), dtype=np.uint64)
    if fmt.width > 16:
        bits = np.random.default_rng(SEED).integers(0, 1 << fmt.width, 50000, dtype=np.uint64)
    v = fp.decode(bits, fmt)
    v = v[np.isfinite(v) & ((v == 0) | (np.abs(v) >= fmt.min_normal))]
    allv = np.unique(fp.decode(np.arange(1 << fmt.width, dtype=np.uint64), fmt)) if fmt.width <= 16 else None
    for k in (1, -1, 3, -2):
        s = fp.step_ulps(v, k, fmt)
        if k > 0:
            assert np.all(s >= v)
        else:
            assert np.all(s <= v)
        if allv is not None:
            allv_f = allv[np.isfinite(allv) | np.isinf(allv)]
            allv_f = allv_f[~np.isnan(allv_f)]
            i = np.searchsorted(allv_f, v)
            # subnormal patterns flush: stepping through them may stay at zero,
            # so only check moves between normal numbers of the same sign
            j = np.clip(i + k, 0, len(allv_f) - 1)
            same = (np.abs(allv_f[j]) >= fmt.min_normal) & (np.abs(v) >= fmt.min_normal) & \
                   (np.sign(allv_f[j]) == np.sign(v))
            assert np.array_equal(s[same], allv_f[j][same])
    assert fp.step_ulps(np.array([np.inf]), -3, fmt)[0] == np.inf
    assert fp.step_ulps(np.array([fmt.max_finite]), 5, fmt)[0] == np.inf
