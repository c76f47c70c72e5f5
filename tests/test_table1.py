# SPDX-License-Identifier: MIT
"""bench/table1.py's report: three builds' columns and the ratios of two-AABB to
each baseline, beside the paper's; bad input one line."""
from __future__ import annotations

import sys

import pytest

from .conftest import ROOT

sys.path.insert(0, str(ROOT / "bench"))
import table1  # noqa: E402


def _row(scene, kind, arch, mrps):
    return {"scene": scene, "kind": kind, "arch": arch, "mrps": mrps, "rays": 100, "counters": {},
            "tri_tests_per_ray": 1.0, "node_l1_hit_rate": 0.9, "tri_l1_hit_rate": 0.9,
            "dram_bytes_per_ray": 10.0, "utilisation": 0.9, "cycles_per_wall_s": 1e5, "mismatches": 0}


def test_three_columns_and_both_ratios():
    rows = [_row("forest", "primary", a, m) for a, m in (("two", 60.0), ("single", 20.0), ("paper", 15.0))]
    unit = {"logic_nand2": None, "flip_flops": 1, "nand2_eq": 0, "area_um2": 1.0, "storage_bits": 10,
            "storage_sram_um2": 1.0}
    gates = {"lib": "nangate45", "rows": [
        {**unit, "unit": f"tni_{k}_{a}", "nand2_eq": n * (10 if k == "top" else 1), "storage_bits": b}
        for a, n, b in (("two", 130.0, 90), ("single", 100.0, 100), ("paper", 200.0, 120))
        for k in ("top", "trv")]}
    g = table1.gates_table(gates)
    assert g["ratio_two_over"]["paper"]["tni"]["logic_ff_nand2"] == pytest.approx(0.65)
    assert g["ratio_two_over"]["single"]["trv"]["storage_bits"] == pytest.approx(0.9)
    md = table1.markdown(rows, g)
    assert ("| forest (Fairy Forest stand-in) | primary 100 | 15.00 | 20.00 | 60.00 | 4.00 | 3.00 | "
            "18.57 | 54.41 | 2.93 |") in md
    assert "| whole T&I (4 TRV, 1 IST, L1s) | 2,000 | 1,000 | 1,300 | 0.65 | 1.30 | 9.2M | 4.1M | 0.45 |" in md


def test_bad_archs_are_one_clear_error():
    with pytest.raises(SystemExit, match="--archs 'two,lean': expected some of two, single, paper"):
        table1.main(["--archs", "two,lean", "--no-synth"])
