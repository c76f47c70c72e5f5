# SPDX-License-Identifier: MIT
"""Invalid parameters stop elaboration, in Verilator and in Icarus, with a
message that names the parameter (rtl/ checks them by instantiating a module
named after the rule; docs/rtl.md)."""
from __future__ import annotations

import shutil
import subprocess

import pytest

from model.buses import ARCHS
from tb.common import sim

RTL = sim.RTL
TOP = "tni_top"
BAD = [
    ({"SLOTS": 3}, "SLOTS_must_be_a_power_of_two"),
    ({"STACK_DEPTH": 0}, "STACK_DEPTH_must_be_1_to_127"),
    ({"ARCH": max(a.value for a in ARCHS.values()) + 1}, "ARCH_is_not_an_architecture"),
    ({"LINE_RECS": 3}, "LINE_RECS_must_be_a_power_of_two"),
    ({"N_TRV": 0}, "N_TRV_must_be_at_least_1"),
    ({"EXP_W": 9, "MAN_W": 23}, "EXP_W_MAN_W_must_fit_a_32_bit_word"),
    ({"L1T_SETS": 48}, "L1T_SETS_and_L1I_SETS_must_be_powers_of_two"),
    ({"IST_LANES": 3}, "IST_LANES_must_be_1_2_or_4"),
    ({"L1T_OOO": 2}, "tni_l1_OOO_must_be_0_or_1"),
    ({"MEM_IST_FIRST": 2}, "MEM_IST_FIRST_must_be_0_or_1"),
    ({"MEM_OUTST": 24}, "tni_fifo_DEPTH_must_be_a_power_of_two"),
    ({"RAY_SPILL_DIV": 129}, "RAY_BLOCK_must_be_0_to_65536_and_RAY_SPILL_DIV_0_to_SLOTS"),
]
# the system (tni_sys, its L2): small cores, so that the bad parameter is the only error
SMALL = {"N_TRV": 1, "SLOTS": 8}
BAD_SYS = [
    ({"N_CORE": 0, **SMALL}, "tni_sys_N_CORE_must_be_at_least_1"),
    ({"N_CORE": 1, "L2_BANKS": 3, **SMALL}, "tni_l2_BANKS_must_be_a_power_of_two"),
]
SOURCES = [str(p) for p in sim.rtl_sources(*sim.all_rtl_modules())]


def verilator(params: dict, top: str = TOP) -> subprocess.CompletedProcess:
    sim.have("verilator")
    return subprocess.run(["verilator", "--lint-only", "-Wno-fatal", f"-I{RTL / 'include'}",
                           "--top-module", top, *(f"-G{k}={v}" for k, v in params.items()),
                           *SOURCES], capture_output=True, text=True, timeout=300)


def icarus(params: dict, tmp_path, top: str = TOP) -> subprocess.CompletedProcess:
    return subprocess.run(["iverilog", "-g2005", "-o", str(tmp_path / "t.vvp"), f"-I{RTL / 'include'}",
                           "-s", top, *(f"-P{top}.{k}={v}" for k, v in params.items()), *SOURCES],
                          capture_output=True, text=True, timeout=300)


@pytest.mark.skipif(not sim.have("verilator"), reason="verilator not available")
def test_verilator_stops_on_bad_parameters():
    assert verilator({}).returncode == 0, "the defaults must elaborate"
    for params, rule in BAD:
        p = verilator(params)
        assert p.returncode != 0 and rule in p.stdout + p.stderr, (params, p.stderr[-2000:])
    assert verilator({"N_CORE": 2, **SMALL}, "tni_sys").returncode == 0, "a small system must elaborate"
    for params, rule in BAD_SYS:
        p = verilator(params, "tni_sys")
        assert p.returncode != 0 and rule in p.stdout + p.stderr, (params, p.stderr[-2000:])


@pytest.mark.skipif(not shutil.which("iverilog"), reason="icarus not available")
def test_icarus_stops_on_bad_parameters(tmp_path):
    assert icarus({}, tmp_path).returncode == 0, "the defaults must elaborate"
    for params, rule in BAD:
        p = icarus(params, tmp_path)
        assert p.returncode != 0 and rule in p.stdout + p.stderr, (params, p.stderr[-2000:])
    assert icarus({"N_CORE": 2, **SMALL}, tmp_path, "tni_sys").returncode == 0, "a small system must elaborate"
    for params, rule in BAD_SYS:
        p = icarus(params, tmp_path, "tni_sys")
        assert p.returncode != 0 and rule in p.stdout + p.stderr, (params, p.stderr[-2000:])
