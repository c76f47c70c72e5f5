# SPDX-License-Identifier: MIT
"""The one-in, one-out stream blocks on their own: tni_skid, tni_stage and
tni_fifo (its own LFSR stalls too).  Random idle on the input, random
backpressure on the output; every beat comes out once and in order, the output
keeps the valid/ready rule, a FIFO's count is the beats inside it, and with no
idle and no backpressure a beat moves every cycle (full throughput)."""
from __future__ import annotations

import os
import random

import cocotb
import pytest
from cocotb.triggers import FallingEdge, ReadOnly

from tb.common import sim
from tb.common.stream import SEED, RuleCheck, reset

WIDTH = 12


async def run_stream(dut, rng, beats: int, idle: float, stall: float, has_count: bool, depth: int):
    """(cycles, max beats inside): every beat checked on its way out."""
    sent = got = 0
    offered = False
    rule = RuleCheck("m")
    cycle = inside_max = 0
    while got < beats:
        await FallingEdge(dut.clk)
        cycle += 1
        assert cycle < 50 * beats + 100, f"stuck: {got} of {beats} beats out after {cycle} cycles"
        if not offered and sent < beats and rng.random() >= idle:
            offered = True
        dut.s_valid.value = int(offered)
        dut.s_data.value = sent % (1 << WIDTH) if offered else rng.getrandbits(WIDTH)
        ready = rng.random() >= stall
        dut.m_ready.value = int(ready)
        await ReadOnly()
        if has_count:
            inside = int(dut.count.value)
            assert inside == sent - got, f"cycle {cycle}: count {inside}, {sent - got} beats inside"
            assert inside <= depth
        mv = dut.m_valid.value == 1
        beat = int(dut.m_data.value) if mv else None
        rule.sample(cycle, mv, ready, beat)
        if mv and ready:
            assert beat == got % (1 << WIDTH), f"cycle {cycle}: beat {beat}, want {got % (1 << WIDTH)}"
            got += 1
        if offered and dut.s_ready.value == 1:
            sent += 1
            offered = False
        inside_max = max(inside_max, sent - got)
    rule.check()
    return cycle, inside_max


@cocotb.test()
async def stream_block(dut):
    rng = random.Random(SEED)
    beats = int(os.environ.get("BEATS", "4000"))
    has_count = os.environ["BLOCK"] == "tni_fifo"
    depth = int(os.environ.get("DEPTH", "2"))
    stalls = int(os.environ.get("STALL_SEED", "0")) != 0
    await reset(dut, after=0)
    # random idle and backpressure, in four mixes
    for idle, stall in ((0.5, 0.1), (0.1, 0.5), (0.3, 0.3), (0.0, 0.7)):
        cycles, inside = await run_stream(dut, rng, beats // 4, idle, stall, has_count, depth)
        dut._log.info(f"idle {idle} stall {stall}: {beats // 4} beats in {cycles} cycles, up to {inside} inside")
        if has_count and stall >= 0.5:
            assert inside == depth, f"the FIFO never filled ({inside} of {depth}) under backpressure"
    # full throughput: a beat every cycle once the pipe is full (not with the LFSR's stalls)
    n = 200
    cycles, _ = await run_stream(dut, rng, n, 0.0, 0.0, has_count, depth)
    dut._log.info(f"no idle, no backpressure: {n} beats in {cycles} cycles")
    if not stalls:
        assert cycles <= n + 2, f"{n} beats took {cycles} cycles: less than a beat per cycle"


BLOCKS = {
    "skid": ("tni_skid", {}),
    "stage": ("tni_stage", {}),
    "fifo2": ("tni_fifo", {"DEPTH": 2}),
    "fifo16": ("tni_fifo", {"DEPTH": 16}),
    "fifo8-stall": ("tni_fifo", {"DEPTH": 8, "STALL_SEED": 11}),
}


@sim.each_simulator()
@pytest.mark.parametrize("name", BLOCKS)
def test_stream_block(name, simulator):
    top, params = BLOCKS[name]
    sim.run(sim=simulator, toplevel=top, modules=sim.rtl_closure(top), test_module="tb.blocks.test_streams",
            parameters={"WIDTH": WIDTH, **params}, build_id=f"{top}-{name}",
            extra_env={"SEED": SEED, "BLOCK": top, **params,
                       "BEATS": 4000 if simulator == "verilator" else 1000})
