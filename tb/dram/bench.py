# SPDX-License-Identifier: MIT
"""cocotb side of a DRAM-model run (tb/hdl/tb_dram_bench.v): clock, reset,
start, wait for `done`; the run is JSON in TNI_DRAM_RUN, its counters go to the
file it names.  Nothing per cycle."""
from __future__ import annotations

import json
import os

import cocotb
from cocotb.clock import Clock
from cocotb.triggers import ClockCycles, RisingEdge

from tb.tni.dram import STATS
from tb.common.sim import PERIOD_NS


@cocotb.test()
async def requests(dut):
    run = json.loads(os.environ["TNI_DRAM_RUN"])
    cocotb.start_soon(Clock(dut.clk, PERIOD_NS, unit="ns").start())
    for name in ("n_reqs", "dram_lat", "dram_cpl"):
        getattr(dut, name + "_in").value = int(run[name])
    dut.rst_in.value = 1
    dut.start_in.value = 0
    await ClockCycles(dut.clk, 4)
    dut.rst_in.value = 0
    await ClockCycles(dut.clk, 1)
    dut.start_in.value = 1
    await RisingEdge(dut.done)
    out = {"lines": int(dut.dram_lines.value), **{k: int(getattr(dut, f"dram_{k}").value) for k in STATS}}
    with open(run["result"], "w") as fh:
        json.dump(out, fh)
