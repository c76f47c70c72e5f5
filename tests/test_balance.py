# SPDX-License-Identifier: MIT
"""bench/balance.py's configuration grid: one factor at a time, bad input one line."""
from __future__ import annotations

import sys

import pytest

from .conftest import ROOT

sys.path.insert(0, str(ROOT / "bench"))
import balance  # noqa: E402


def test_factors_are_fields_of_the_build():
    assert balance.parse_factors("n_trv=2,8;n_ist=2") == [("n_trv", 2), ("n_trv", 8), ("n_ist", 2)]
    assert {n for n, _ in balance.parse_factors(balance.FACTORS)} == set(balance.NAMES)


@pytest.mark.parametrize("text, message", [("ways=2", "'ways' is not one of"), ("slots=big", "is not NAME=N,N")])
def test_bad_factors_are_one_clear_error(text, message):
    with pytest.raises(SystemExit, match=message):
        balance.parse_factors(text)


def test_a_factor_the_build_refuses_is_one_clear_error():
    with pytest.raises(SystemExit, match="slots=48: SLOTS=48: must be a power of two"):
        balance.main(["--factors", "slots=48", "--out", "/nonexistent"])
