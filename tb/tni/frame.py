# SPDX-License-Identifier: MIT
"""cocotb side of a T&I run: clock, reset, start, poll `done`; nothing per cycle.

The host (tb/tni/host.py) writes the memory image and the rays, and passes the
run as JSON in TNI_RUN; this test writes the cycle counts and counters back to
the JSON file named there.  A run may reset the unit in the middle of the frame
(`reset_at` cycles after the start) and then trace the whole frame again.
"""
from __future__ import annotations

import json
import os
import sys
import time

import cocotb
from cocotb.clock import Clock
from cocotb.triggers import ClockCycles, First, RisingEdge, Timer

from model.buses import COUNTER_NAMES as COUNTERS   # tni_top's counters port, in order
from tb.common.sim import PERIOD_NS                  # 500 MHz
from tb.tni.dram import STATS as DRAM_STATS         # tb_dram's counters (tb_tni's dram_<name> ports)


async def _reset(dut, cycles=8):
    dut.rst_in.value = 1
    dut.start_in.value = 0
    await ClockCycles(dut.clk, cycles)
    dut.rst_in.value = 0
    await ClockCycles(dut.clk, 1)


@cocotb.test()
async def frame(dut):
    run = json.loads(os.environ["TNI_RUN"])
    cocotb.start_soon(Clock(dut.clk, PERIOD_NS, unit="ns").start())
    for name in ("n_rays", "core_block", "cfg_two_base", "cfg_classic_base", "cfg_tri_base", "dram_lat",
                 "dram_cpl", "dram_jit", "src_stall_pct", "sink_stall_pct", "seed"):
        getattr(dut, name + "_in").value = int(run[name])
    n = int(run["n_rays"])
    poll = int(run.get("poll_cycles", 20000))
    # deadlocks are caught by the stuck check below; this only bounds a runaway run
    max_cycles = int(run.get("max_cycles", 2000 * n + 200000))
    t0 = time.time()
    await _reset(dut)
    resets = 0
    if run.get("reset_at"):
        dut.start_in.value = 1
        await ClockCycles(dut.clk, int(run["reset_at"]))
        resets = 1
        partial = int(dut.hits_done.value)
        await _reset(dut)
        print(f"reset after {run['reset_at']} cycles with {partial} of {n} rays answered",
              file=sys.stderr)
    dut.start_in.value = 1
    sim_cycles = 0
    last_print = 0.0
    timeout = False
    stuck_limit = int(run.get("stuck_cycles", 200000))
    last_done, last_change = -1, 0
    while not int(dut.done.value):
        # wakes at `done` (a value-change callback, not a per-cycle one) or every
        # `poll` cycles for the progress and stuck checks, so a short run ends
        # when its last hit is out instead of at the next poll
        t_poll = Timer(poll * PERIOD_NS, unit="ns")
        fired = await First(RisingEdge(dut.done), t_poll)
        sim_cycles += poll if fired is t_poll else 0
        now = time.time()
        if run.get("progress") and now - last_print > 0.5:
            # the host shows it (tb/tni/host.py): the simulator's own log stays quiet
            done = int(dut.hits_done.value)
            tmp = run["progress"] + ".tmp"
            with open(tmp, "w") as fh:
                json.dump({"hits_done": done, "cycles": sim_cycles,
                           "cycles_per_s": sim_cycles / max(now - t0, 1e-9)}, fh)
            os.replace(tmp, run["progress"])
            last_print = now
        done_now = int(dut.hits_done.value)
        if done_now != last_done:
            last_done, last_change = done_now, sim_cycles
        if sim_cycles > max_cycles or sim_cycles - last_change > stuck_limit:
            timeout = True
            break
    wall = time.time() - t0
    cnt = int(dut.counters.value)
    out = {
        "timeout": timeout,
        "hits_done": int(dut.hits_done.value),
        "first_cycle": int(dut.first_cycle.value),
        "last_cycle": int(dut.last_cycle.value),
        "cycle": int(dut.cycle.value),
        "dram_lines": int(dut.dram_lines.value),
        "rule_errors": int(dut.rule_errors.value),
        "resets": resets,
        "wall_s": wall,
        "counters": {k: (cnt >> (32 * i)) & 0xFFFFFFFF for i, k in enumerate(COUNTERS)},
        "dram": {k: int(getattr(dut, f"dram_{k}").value) for k in DRAM_STATS},
        "l2": {"hits": int(dut.l2_hits.value), "misses": int(dut.l2_misses.value)},
        "core_rays": [(int(dut.core_rays.value) >> (32 * i)) & 0xFFFFFFFF
                      for i in range(len(dut.core_rays.value) // 32)],
        "trv_rays": [(int(dut.trv_rays.value) >> (32 * i)) & 0xFFFFFFFF
                     for i in range(len(dut.trv_rays.value) // 32)],
    }
    with open(run["result"], "w") as fh:
        json.dump(out, fh)
    assert not timeout, f"no answer for every ray after {max_cycles} cycles ({out['hits_done']} of {n})"
