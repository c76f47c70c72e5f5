# SPDX-License-Identifier: MIT
"""tni_mem_arb on its own: N request ports that keep the valid/ready rule, a
memory that takes requests under random backpressure and answers in order after
a random latency (the line's data is its address), and ports that take their
responses under random backpressure.  Every port gets exactly its own lines
back, in its order; no more than OUTST requests are in flight; the memory-side
request and every port's response keep the rule; every waiting port is granted
within N grants, or, with a FIRST class of ports, every waiting port of the
class within as many grants as the class has ports (one of them a grant held
for a port outside it); the other ports' waits have no bound (that they are
passed only by the class is tni_arb's own check, on in this build)."""
from __future__ import annotations

import os
import random

import cocotb
import pytest
from cocotb.triggers import FallingEdge, ReadOnly

from tb.common import sim
from tb.common.stream import SEED, RuleCheck, reset

ADDR_W, LINE_BITS = 16, 16


@cocotb.test()
async def mem_arb(dut):
    n, outst, first = int(os.environ["N"]), int(os.environ["OUTST"]), int(os.environ["FIRST"])
    # the grants to others a waiting port may see; None: no bound (outside the FIRST class)
    in_class = bin(first).count("1")
    bound = [n if not first else in_class if first >> p & 1 else None for p in range(n)]
    per_port = int(os.environ.get("REQUESTS", "1500"))
    rng = random.Random(SEED)
    await reset(dut, zero=("s_req_valid", "s_req_addr", "s_rsp_ready", "m_req_ready", "m_rsp_valid",
                           "m_rsp_data"), after=0)
    addrs = [[(p << 12) | k for k in range(per_port)] for p in range(n)]
    sent, got = [0] * n, [[] for _ in range(n)]
    offered = [False] * n
    waited = [0] * n                 # grants to others while port p waited
    mem_q: list[tuple[int, int]] = []  # (cycle it may answer, address), in request order
    in_flight = peak = cycle = 0
    rule_req = RuleCheck("m_req")
    rule_rsp = [RuleCheck(f"s_rsp[{p}]") for p in range(n)]
    while sum(len(g) for g in got) < n * per_port:
        await FallingEdge(dut.clk)
        cycle += 1
        assert cycle < 40 * n * per_port, "arbiter stuck"
        for p in range(n):
            if not offered[p] and sent[p] < per_port and rng.random() < 0.5:
                offered[p] = True
        dut.s_req_valid.value = sum(1 << p for p in range(n) if offered[p])
        dut.s_req_addr.value = sum((addrs[p][sent[p]] if offered[p] else 0) << (p * ADDR_W) for p in range(n))
        rsp_ready = [rng.random() >= 0.3 for _ in range(n)]
        dut.s_rsp_ready.value = sum(1 << p for p in range(n) if rsp_ready[p])
        req_ready = rng.random() >= 0.2
        dut.m_req_ready.value = int(req_ready)
        answer = bool(mem_q) and mem_q[0][0] <= cycle
        dut.m_rsp_valid.value = int(answer)
        dut.m_rsp_data.value = mem_q[0][1] if answer else 0
        await ReadOnly()
        qv = dut.m_req_valid.value == 1
        qa = int(dut.m_req_addr.value) if qv else None
        rule_req.sample(cycle, qv, req_ready, qa)
        if qv and req_ready:
            in_flight += 1
            peak = max(peak, in_flight)
            assert in_flight <= outst, f"cycle {cycle}: {in_flight} requests in flight, OUTST {outst}"
            mem_q.append((max(cycle + rng.randint(1, 25), mem_q[-1][0] if mem_q else 0), qa))
            port = qa >> 12
            for p in range(n):
                waited[p] = 0 if p == port else waited[p] + offered[p]
                if bound[p] is not None:
                    assert waited[p] <= bound[p], f"cycle {cycle}: port {p} waited {waited[p]} grants"
        rv = int(dut.s_rsp_valid.value)
        data = int(dut.s_rsp_data.value)
        for p in range(n):
            v = bool(rv >> p & 1)
            rule_rsp[p].sample(cycle, v, rsp_ready[p], data if v else None)
            if v and rsp_ready[p]:
                want = addrs[p][len(got[p])]
                assert data == want, f"cycle {cycle}: port {p} got line {data:#x}, want {want:#x}"
                got[p].append(data)
        if answer and dut.m_rsp_ready.value == 1:
            mem_q.pop(0)
            in_flight -= 1
        ready = int(dut.s_req_ready.value)
        for p in range(n):
            if offered[p] and ready >> p & 1:
                sent[p] += 1
                offered[p] = False
    rule_req.check()
    for r in rule_rsp:
        r.check()
    dut._log.info(f"{n} ports x {per_port} lines in {cycle} cycles, up to {peak} in flight (OUTST {outst})")
    assert peak == outst, f"the order queue never filled ({peak} of {outst}): OUTST untested"


@sim.each_simulator()
@pytest.mark.parametrize("n,outst,first", [(2, 4, 0), (3, 8, 0), (1, 2, 0), (3, 4, 0b100), (4, 4, 0b1010)])
def test_mem_arb(n, outst, first, simulator):
    sim.run(sim=simulator, toplevel="tni_mem_arb", modules=sim.rtl_closure("tni_mem_arb"),
            test_module="tb.blocks.test_mem_arb",
            parameters={"N": n, "ADDR_W": ADDR_W, "LINE_BITS": LINE_BITS, "OUTST": outst, "FIRST": first},
            build_id=f"tni_mem_arb-n{n}-o{outst}-f{first}",
            extra_env={"SEED": SEED, "N": n, "OUTST": outst, "FIRST": first})
