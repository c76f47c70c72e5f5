# SPDX-License-Identifier: MIT
"""tni_arb on its own: N inputs that follow the valid/ready rule, random output
backpressure.  Every beat comes out exactly once, each input's beats in order
with the right index, every waiting input is served within N transfers, and
the output follows the rule.  The same bench on HOLD=0 (the arbiter as it was
before the fix: a fresh choice every cycle) must see the rule broken, which
shows that the check can fail."""
from __future__ import annotations

import os
import random

import cocotb
import pytest
from cocotb.triggers import FallingEdge, ReadOnly

from tb.common import sim
from tb.common.stream import SEED, RuleCheck, reset

N, WIDTH = 3, 16


@cocotb.test()
async def arbitrate(dut):
    rng = random.Random(SEED)
    beats = int(os.environ.get("BEATS", "3000"))
    await reset(dut, after=0)
    queues = [[(i << 12) | k for k in range(beats)] for i in range(N)]
    sent = [0] * N              # beats accepted per input
    valid = [False] * N
    got = [[] for _ in range(N)]
    waited = [0] * N            # transfers of others while input i waited
    rule = RuleCheck("m")
    cycle = 0
    while sum(len(g) for g in got) < N * beats:
        await FallingEdge(dut.clk)
        cycle += 1
        assert cycle < 20 * N * beats, "arbiter stuck"
        # drive this cycle: a beat once offered stays until taken (the rule)
        for i in range(N):
            if not valid[i] and sent[i] < beats and rng.random() < 0.6:
                valid[i] = True
        data = 0
        for i in range(N):
            if valid[i]:
                data |= queues[i][sent[i]] << (i * WIDTH)
        dut.s_data.value = data
        dut.s_valid.value = sum(1 << i for i in range(N) if valid[i])
        ready = rng.random() >= 0.4
        dut.m_ready.value = int(ready)
        # what the next rising edge transfers, once the logic has settled
        await ReadOnly()
        ready_in = int(dut.s_ready.value)
        mv = dut.m_valid.value == 1
        beat = (int(dut.m_index.value), int(dut.m_data.value)) if mv else None
        rule.sample(cycle, mv, ready, beat)
        if mv and ready:
            idx, d = beat
            got[idx].append(d)
            for i in range(N):
                waited[i] = 0 if i == idx else waited[i] + (1 if valid[i] else 0)
        for i in range(N):
            if valid[i] and ready_in >> i & 1:
                sent[i] += 1
                valid[i] = False
    for i in range(N):
        assert got[i] == queues[i], f"input {i}: beats lost, duplicated or out of order"
    assert max(waited) <= N, waited
    expect_break = os.environ.get("EXPECT_RULE_BREAK") == "1"
    dut._log.info(f"{N * beats} beats in {cycle} cycles, rule breaks {rule.breaks}")
    if expect_break:
        assert rule.breaks > 0, "HOLD=0 should change its choice under backpressure"
    else:
        rule.check()


@sim.each_simulator()
@pytest.mark.parametrize("hold", [1, 0], ids=["hold", "no-hold"])
def test_arb(hold, simulator):
    sim.run(sim=simulator, toplevel="tni_arb", modules=sim.rtl_closure("tni_arb"),
            test_module="tb.blocks.test_arb", parameters={"N": N, "WIDTH": WIDTH, "HOLD": hold},
            build_id=f"tni_arb-h{hold}",
            extra_env={"SEED": SEED, "EXPECT_RULE_BREAK": int(hold == 0)})
