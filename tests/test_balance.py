# SPDX-License-Identifier: MIT
"""bench/balance.py's configuration grid: one factor at a time, bad input one line."""
from __future__ import annotations

import json
import shutil
import sys

import pytest

from .conftest import ROOT

sys.path.insert(0, str(ROOT / "bench"))
import balance  # noqa: E402


def test_factors_are_fields_of_the_build():
    assert balance.parse_factors("n_trv=2,8;n_ist=2") == [{"n_trv": 2}, {"n_trv": 8}, {"n_ist": 2}]
    assert balance.parse_factors("mem_outst+mem_ist_first=16+1,32+0") == [
        {"mem_outst": 16, "mem_ist_first": 1}, {"mem_outst": 32, "mem_ist_first": 0}]
    assert {n for f in balance.parse_factors(balance.FACTORS) for n in f} == set(balance.NAMES)


@pytest.mark.parametrize("text, message", [("ways=2", "'ways' is not one of"), ("slots=big", "is not NAME=N,N"),
                                           ("mem_outst+mem_ist_first=16", "a value for each of")])
def test_bad_factors_are_one_clear_error(text, message):
    with pytest.raises(SystemExit, match=message):
        balance.parse_factors(text)


def test_a_factor_the_build_refuses_is_one_clear_error():
    with pytest.raises(SystemExit, match="slots=48: SLOTS=48: must be a power of two"):
        balance.main(["--factors", "slots=48", "--out", "/nonexistent"])


def test_bad_kinds_are_one_clear_error():
    with pytest.raises(SystemExit, match="--kinds 'reflection': expected primary and/or shadow"):
        balance.main(["--kinds", "reflection", "--out", "/nonexistent"])


@pytest.mark.skipif(not shutil.which("verilator"), reason="verilator missing")
def test_a_grid_runs_through_the_rtl(tmp_path):
    """The default and one factor on a tiny frame, primary and shadow rays: every
    hit checked, the table and the JSON written."""
    assert balance.main(["--scenes", "default", "--kinds", "primary,shadow", "--res", "12x8",
                         "--factors", "mem_outst+mem_ist_first=16+1", "--jobs", "1", "--out", str(tmp_path)]) == 0
    rows = json.loads((tmp_path / "balance.json").read_text())["rows"]
    assert [(r["kind"], r["config"]) for r in rows] == [
        ("primary", "default"), ("primary", "memory requests in flight 16, triangle misses first 1"),
        ("shadow", "default"), ("shadow", "memory requests in flight 16, triangle misses first 1")]
    assert all(r["mismatches"] == 0 and r["mrps"] > 0 for r in rows)
    assert "| default | shadow | default |" in (tmp_path / "balance.md").read_text()
