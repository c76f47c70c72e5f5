# SPDX-License-Identifier: MIT
"""Bit-exact emulation of the T&I unit's parameterised floating-point format.

Values are carried as numpy float64 arrays that hold only numbers representable in
the active format (plus +-0, +-inf and NaN).  Every operation computes the float64
result and rounds it once to the format.  For +, -, x and / this is exactly the
correctly rounded p-bit result whenever 53 >= 2p + 2 (double rounding is innocuous,
Figueroa 1995); for the directed modes the float64 rounding error is recovered
exactly (TwoSum for +/-, products of <= 26-bit significands are exact) so that
directed rounding is exact too.  tests/test_fp.py proves this against
``fractions.Fraction``.

Format rules (shared with the RTL, see docs/numerics.md):

* IEEE layout: sign, EXP_W-bit biased exponent, MAN_W-bit fraction.
* FTZ/DAZ: subnormal inputs decode to a signed zero; a result whose magnitude,
  rounded to p = MAN_W + 1 bits with an unbounded exponent, is below 2**emin is
  flushed to a zero of the result's sign ("tininess after rounding").
* Overflow: RNE -> +-inf; RTZ -> +-max; RDN/RUP -> +-max or +-inf by direction.
* NaN: any NaN result is the canonical quiet NaN (sign 0, exponent all ones,
  fraction MSB set).  Comparisons with NaN are false.
* Exact zero sums are +0, except in RDN where they are -0, and (-0)+(-0) = -0
  (IEEE 754 section 6.3).
* min_num / max_num ignore a NaN operand (IEEE maxNum); on equality, including
  -0 vs +0, they return the first operand.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# Rounding modes (the encoding the RTL uses on its rounding-mode inputs).
RNE = 0  # round to nearest, ties to even
RTZ = 1  # toward zero
RDN = 2  # toward -inf
RUP = 3  # toward +inf
MODE_NAMES = {"rne": RNE, "rtz": RTZ, "rdn": RDN, "rup": RUP}

_MAG = np.uint64(0x7FFF_FFFF_FFFF_FFFF)
_SIGN = np.uint64(0x8000_0000_0000_0000)


@dataclass(frozen=True)
class Format:
    """A float format with ``exp_w`` exponent and ``man_w`` fraction bits."""

    exp_w: int = 8
    man_w: int = 23

    def __post_init__(self):
        # 2..9 exponent bits keep every product and quotient inside float64's
        # normal range; p <= 25 keeps double rounding innocuous (53 >= 2p + 2).
        if not (2 <= self.exp_w <= 9):
            raise ValueError(f"EXP_W={self.exp_w}: must be in 2..9")
        if not (1 <= self.man_w <= 24):
            raise ValueError(f"MAN_W={self.man_w}: must be in 1..24")
        if self.width > 32:
            raise ValueError(f"EXP_W+MAN_W+1={self.width}: must fit a 32-bit word")

    @property
    def p(self) -> int:
        return self.man_w + 1

    @property
    def width(self) -> int:
        return 1 + self.exp_w + self.man_w

    @property
    def bias(self) -> int:
        return (1 << (self.exp_w - 1)) - 1

    @property
    def emin(self) -> int:
        return 1 - self.bias

    @property
    def emax(self) -> int:
        return self.bias

    @property
    def min_normal(self) -> float:
        return 2.0 ** self.emin

    @property
    def max_finite(self) -> float:
        return (2.0 - 2.0 ** -self.man_w) * 2.0 ** self.emax

    @property
    def eps(self) -> float:
        """Unit roundoff u = 2**-p."""
        return 2.0 ** -self.p

    @property
    def name(self) -> str:
        return f"{self.exp_w}/{self.man_w}"

    @classmethod
    def parse(cls, text: str) -> "Format":
        try:
            e, m = (int(v) for v in str(text).split("/"))
        except ValueError:
            raise ValueError(f"format {text!r}: expected EXP_W/MAN_W, e.g. 8/23") from None
        return cls(e, m)


FP32 = Format(8, 23)


def _as64(x) -> np.ndarray:
    return np.asarray(x, dtype=np.float64)


_TINY32 = np.float32(2.0 ** -126)


def _round_core(x: np.ndarray, err, fmt: Format, mode: int) -> np.ndarray:
    """Round float64 ``x`` (exact value x + err, err of |err| <= ulp53(x)/2) to fmt.

    ``err`` may be None (exact) or an array whose sign is that of exact - x.
    """
    with np.errstate(all="ignore"):
        if fmt.exp_w == 8 and fmt.man_w == 23:
            return _round_fp32(_as64(x), err, mode)
        return _round_generic(_as64(x), err, fmt, mode)


def _round_fp32(x: np.ndarray, err, mode: int) -> np.ndarray:
    """Fast path for 8/23: the hardware float32 conversion rounds to nearest even;
    directed modes step one ulp where it rounded the wrong way.  Results that are
    tiny, zero, infinite or NaN are redone by the generic path (FTZ, overflow)."""
    r32 = x.astype(np.float32)
    if mode != RNE:
        r64 = r32.astype(np.float64)
        lo = r64 < x   # result below the exact value
        hi = r64 > x   # result above it
        if err is not None:
            on = r64 == x
            lo |= on & (err > 0)
            hi |= on & (err < 0)
        if mode == RDN:
            r32 = np.where(hi, np.nextafter(r32, np.float32(-np.inf)), r32)
        elif mode == RUP:
            r32 = np.where(lo, np.nextafter(r32, np.float32(np.inf)), r32)
        else:
            r32 = np.where(hi & (x > 0), np.nextafter(r32, np.float32(0)), r32)
            r32 = np.where(lo & (x < 0), np.nextafter(r32, np.float32(0)), r32)
    a = np.abs(r32)
    # |r| == 2**-126 too: float32 rounds on the subnormal grid, FTZ after rounding does not
    special = ~(a > _TINY32) | (a == np.float32(np.inf))
    r = r32.astype(np.float64)
    if special.any():
        ii = np.nonzero(special)
        r[ii] = _round_generic(x[ii], None if err is None else _as64(err)[ii], FP32, mode)
    return r


def _round_generic(x: np.ndarray, err, fmt: Format, mode: int) -> np.ndarray:
    k = 52 - fmt.man_w
    mask = np.uint64((1 << k) - 1)
    finite = np.isfinite(x)
    xf = np.where(finite, x, 0.0)
    bits = xf.view(np.uint64)
    sign = bits & _SIGN
    mag = bits & _MAG
    low = mag & mask
    trunc = mag & ~mask
    if mode == RNE:
        half = np.uint64(1 << (k - 1))
        lsb = (mag >> np.uint64(k)) & np.uint64(1)
        rmag = (mag + (half - np.uint64(1)) + lsb) & ~mask
        away = None
    else:
        neg = sign != 0
        if mode == RTZ:
            away = np.zeros(x.shape, dtype=bool)
        elif mode == RDN:
            away = neg
        elif mode == RUP:
            away = ~neg
        else:
            raise ValueError(f"unknown rounding mode {mode}")
        up = np.where(low != 0, trunc + np.uint64(1 << k), trunc)
        rmag = np.where(away, up, trunc)
        if err is not None:
            err = _as64(err)
            on_grid = (low == 0) & (mag != 0)
            # err as a change of magnitude: exact_mag - x_mag
            emag = np.where(sign != 0, -err, err)
            emag = np.where(finite, emag, 0.0)
            step = np.uint64(1 << k)
            rmag = np.where(on_grid & ~away & (emag < 0), trunc - step, rmag)
            rmag = np.where(on_grid & away & (emag > 0), trunc + step, rmag)
    r = (rmag | sign).view(np.float64)
    a = np.abs(r)
    # FTZ after rounding (unbounded exponent): flush to a zero of x's sign.
    tiny = a < fmt.min_normal
    r = np.where(tiny, np.where(sign != 0, -0.0, 0.0), r)
    over = a > fmt.max_finite
    if over.any():
        neg = sign != 0
        if mode == RNE:
            big = np.full(x.shape, np.inf)
        elif mode == RTZ:
            big = np.full(x.shape, fmt.max_finite)
        elif mode == RDN:
            big = np.where(neg, np.inf, fmt.max_finite)
        else:
            big = np.where(neg, fmt.max_finite, np.inf)
        r = np.where(over, np.where(neg, -big, big), r)
    # non-finite x: infinities stay, NaN becomes the canonical NaN
    r = np.where(finite, r, x)
    return r


def quantize(x, fmt: Format = FP32, mode: int = RNE) -> np.ndarray:
    """Round arbitrary float64 values (taken as exact) into the format."""
    with np.errstate(all="ignore"):
        return _round_core(_as64(x), None, fmt, mode)


def add(a, b, fmt: Format = FP32, mode: int = RNE) -> np.ndarray:
    a = _as64(a)
    b = _as64(b)
    with np.errstate(all="ignore"):
        s = a + b
        err = None
        if mode != RNE:
            bb = s - a
            err = (a - (s - bb)) + (b - bb)  # TwoSum: exact a + b - s
        r = _round_core(s, err, fmt, mode)
        # sign of an exact zero sum (IEEE 754 6.3)
        zero = r == 0
        if zero.any():
            both_neg = np.signbit(a) & np.signbit(b) & (a == 0) & (b == 0)
            exact_zero = zero & (s == 0)
            if mode == RDN:
                both_pos = ~np.signbit(a) & ~np.signbit(b) & (a == 0) & (b == 0)
                zs = np.where(both_pos, 0.0, -0.0)
            else:
                zs = np.where(both_neg, -0.0, 0.0)
            r = np.where(exact_zero, zs, r)
    return r


def sub(a, b, fmt: Format = FP32, mode: int = RNE) -> np.ndarray:
    return add(a, -_as64(b), fmt, mode)


def mul(a, b, fmt: Format = FP32, mode: int = RNE) -> np.ndarray:
    # p <= 25: the product of two significands has <= 50 bits, exact in float64.
    with np.errstate(all="ignore"):
        return _round_core(_as64(a) * _as64(b), None, fmt, mode)


def div(a, b, fmt: Format = FP32, mode: int = RNE) -> np.ndarray:
    """Correctly rounded a / b.  Only RNE (the only mode the RTL divides in)."""
    if mode != RNE:
        raise ValueError("div: only RNE is supported")
    with np.errstate(all="ignore"):
        return _round_core(_as64(a) / _as64(b), None, fmt, mode)


def rcp(b, fmt: Format = FP32) -> np.ndarray:
    return div(1.0, b, fmt)


def min_num(a, b) -> np.ndarray:
    """IEEE minNum; NaN operand ignored; ties return ``a``."""
    a = _as64(a)
    b = _as64(b)
    return np.where(np.isnan(a) | (b < a), b, a)


def max_num(a, b) -> np.ndarray:
    a = _as64(a)
    b = _as64(b)
    return np.where(np.isnan(a) | (b > a), b, a)


def step_ulps(x, k: int, fmt: Format = FP32) -> np.ndarray:
    """Move x by k ulps (k > 0 toward +inf, k < 0 toward -inf) on the format's
    ordered bit patterns: key = +bits for sign 0, -(magnitude) for sign 1, so -0 and
    +0 are one point; the move saturates at +-inf, lands on zero through the
    (flushed) subnormal patterns, and leaves infinities and NaN alone."""
    x = _as64(x)
    if k == 0:
        return x
    if fmt.exp_w == 8 and fmt.man_w == 23:
        b = x.astype(np.float32).view(np.int32).astype(np.int64)
    else:
        b = encode(x, fmt).astype(np.int64)
    sign = np.int64(1 << (fmt.width - 1))
    mag = b & (sign - 1)
    key = np.where(b & sign, -mag, mag) + k
    inf_bits = np.int64(((1 << fmt.exp_w) - 1) << fmt.man_w)
    key = np.clip(key, -inf_bits, inf_bits)
    nb = np.where(key < 0, sign | -key, key)
    if fmt.exp_w == 8 and fmt.man_w == 23:
        y = nb.astype(np.uint32).view(np.float32).astype(np.float64)
        y = np.where(np.abs(y) < 2.0 ** -126, np.where(key < 0, -0.0, 0.0), y)  # DAZ
    else:
        y = decode(nb.astype(np.uint64), fmt)
    return np.where(np.isfinite(x), y, x)


# ---------------------------------------------------------------- bit encoding

def encode(x, fmt: Format = FP32) -> np.ndarray:
    """Format values (float64) -> uint32 bit patterns (low ``fmt.width`` bits)."""
    x = _as64(x)
    bits = x.view(np.uint64)
    sign = (bits >> np.uint64(63)).astype(np.uint32)
    e64 = ((bits >> np.uint64(52)) & np.uint64(0x7FF)).astype(np.int64)
    f64 = bits & np.uint64((1 << 52) - 1)
    e = e64 - 1023 + fmt.bias
    frac = (f64 >> np.uint64(52 - fmt.man_w)).astype(np.uint32)
    emask = (1 << fmt.exp_w) - 1
    zero = x == 0
    inf = np.isinf(x)
    nan = np.isnan(x)
    e = np.where(zero, 0, e)
    frac = np.where(zero | inf, 0, frac)
    e = np.where(inf | nan, emask, e)
    frac = np.where(nan, np.uint32(1 << (fmt.man_w - 1)), frac).astype(np.uint32)
    sign = np.where(nan, 0, sign).astype(np.uint32)
    return (sign << np.uint32(fmt.width - 1)) | (e.astype(np.uint32) << np.uint32(fmt.man_w)) | frac


def decode(bits, fmt: Format = FP32) -> np.ndarray:
    """uint32 bit patterns -> float64 values; subnormals read as signed zero (DAZ)."""
    bits = np.asarray(bits, dtype=np.uint64)
    sign = (bits >> np.uint64(fmt.width - 1)) & np.uint64(1)
    e = ((bits >> np.uint64(fmt.man_w)) & np.uint64((1 << fmt.exp_w) - 1)).astype(np.int64)
    frac = bits & np.uint64((1 << fmt.man_w) - 1)
    emask = (1 << fmt.exp_w) - 1
    val = np.ldexp(1.0 + frac.astype(np.float64) / (1 << fmt.man_w), e - fmt.bias)
    val = np.where(e == 0, 0.0, val)
    val = np.where(e == emask, np.where(frac == 0, np.inf, np.nan), val)
    return np.where(sign == 1, -val, val)
