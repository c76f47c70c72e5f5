# SPDX-License-Identifier: MIT
"""tni_l1 on its own, against the cache rule of model/cache.py.

Random requests from a working set a little larger than the cache (hits,
conflict misses, hits under a miss, bypass requests), random idle on the input,
random backpressure on the output and on the memory's request port, responses in
order after a random latency.  Checked:

- every request answered once, in order, with its sideband and the record memory
  holds at its address (a bypass: the sideband only);
- the line requests are exactly the model's misses, in order (a line is fetched
  once), and the hit and miss counters equal the model's;
- the L1 takes every memory response the cycle it is offered (its header's
  promise: the shared memory port never waits on one cache);
- both output streams keep the valid/ready rule;
- nothing more comes out once every request is answered.

Over the SETS/WAYS/LINE_RECS/PEND/MSHR corners (one set, one way, one record per
line, one outstanding miss), and with the pending FIFO's own random stalls."""
from __future__ import annotations

import os
import random

import cocotb
import pytest
from cocotb.triggers import FallingEdge, ReadOnly

from model.cache import L1Model
from tb.common import sim
from tb.common.stream import SEED, RuleCheck, reset

ADDR_W = 16


def word(addr: int, bits: int) -> int:
    """What memory holds in the record at byte address addr."""
    return ((addr * 0x9E3779B1) >> 5 ^ addr) % (1 << bits)


@cocotb.test()
async def l1(dut):
    p = {k: int(os.environ[k]) for k in ("REC_BITS", "LINE_RECS", "SETS", "WAYS", "PEND", "MSHR", "USER_W")}
    n = int(os.environ.get("REQUESTS", "3000"))
    rng = random.Random(SEED)
    rb = p["REC_BITS"] // 8
    model = L1Model(rec_bytes=rb, line_recs=p["LINE_RECS"], sets=p["SETS"], ways=p["WAYS"])
    lb = model.line_bytes
    # the working set: a few lines more than the cache holds, tags spread over the address
    pool = rng.sample(range(0, 1 << ADDR_W, lb), p["SETS"] * p["WAYS"] * 2 + 3)
    reqs, expect, misses = [], [], []
    recent: list[int] = []
    for _ in range(n):
        line = rng.choice(recent) if recent and rng.random() < 0.5 else rng.choice(pool)
        recent = (recent + [line])[-4:]
        rec = rng.randrange(p["LINE_RECS"])
        addr = line + rec * rb + rng.randrange(rb)        # the offset in a record is ignored
        user = rng.getrandbits(p["USER_W"])
        bypass = rng.random() < 0.05
        reqs.append((addr, user, bypass))
        if bypass:
            expect.append((None, user))
            continue
        if not model.lookup(addr):
            misses.append(model.line_of(addr))
        expect.append((word(addr - addr % rb, p["REC_BITS"]), user))

    await reset(dut, zero=("s_valid", "m_ready", "mem_req_ready", "mem_rsp_valid", "s_addr", "s_user",
                           "s_bypass", "mem_rsp_data"), after=0)

    def line_data(addr: int) -> int:
        return sum(word(addr + k * rb, p["REC_BITS"]) << (k * p["REC_BITS"]) for k in range(p["LINE_RECS"]))

    idle, stall, mstall = 0.2, 0.3, 0.3
    i = cycle = 0
    offered = False
    got, req_addrs = [], []
    rsp_queue: list[tuple[int, int]] = []      # (cycle it may leave, line address), in order
    rule_m, rule_req = RuleCheck("m"), RuleCheck("mem_req")
    refused_rsp = 0
    tail = 0                                   # cycles after the last answer
    while tail < 50:
        await FallingEdge(dut.clk)
        cycle += 1
        assert cycle < 40 * n + 2000, f"stuck: {len(got)} of {n} answered after {cycle} cycles"
        if not offered and i < n and rng.random() >= idle:
            offered = True
        if offered:
            addr, user, bypass = reqs[i]
            dut.s_addr.value, dut.s_user.value, dut.s_bypass.value = addr, user, int(bypass)
        dut.s_valid.value = int(offered)
        ready = rng.random() >= stall
        dut.m_ready.value = int(ready)
        dut.mem_req_ready.value = int(rng.random() >= mstall)
        rsp = bool(rsp_queue) and rsp_queue[0][0] <= cycle
        dut.mem_rsp_valid.value = int(rsp)
        if rsp:
            dut.mem_rsp_data.value = line_data(rsp_queue[0][1])
        await ReadOnly()
        if offered and dut.s_ready.value == 1:
            offered = False
            i += 1
        mv = dut.m_valid.value == 1
        # a bypass's data is undefined (X in Icarus): None where it does not resolve
        data = dut.m_data.value
        beat = (int(data) if data.is_resolvable else None, int(dut.m_user.value)) if mv else None
        rule_m.sample(cycle, mv, ready, beat)
        if mv and ready:
            assert len(got) < n, f"cycle {cycle}: an answer more than the {n} requests"
            want = expect[len(got)]
            k = len(got)
            assert beat[1] == want[1] and (want[0] is None or beat[0] == want[0]), \
                f"request {k} ({reqs[k]}): got (data, user) {beat}, want {want}"
            got.append(beat)
        qv = dut.mem_req_valid.value == 1
        qready = dut.mem_req_ready.value == 1
        qaddr = int(dut.mem_req_addr.value) if qv else None
        rule_req.sample(cycle, qv, qready, qaddr)
        if qv and qready:
            k = len(req_addrs)
            assert k < len(misses) and qaddr == misses[k], \
                f"cycle {cycle}: line request {k} for {qaddr:#x}, the model's misses are {misses[k:k + 3]}"
            req_addrs.append(qaddr)
            rsp_queue.append((max(cycle + rng.randint(2, 30), rsp_queue[-1][0] if rsp_queue else 0), qaddr))
        if rsp:
            if dut.mem_rsp_ready.value == 1:
                rsp_queue.pop(0)
            else:
                refused_rsp += 1
        if len(got) == n:
            tail += 1
    rule_m.check()
    rule_req.check()
    assert refused_rsp == 0, f"the L1 refused a memory response on {refused_rsp} cycles"
    assert req_addrs == misses, f"{len(req_addrs)} line requests, the model misses {len(misses)}"
    hits, miss_cnt = int(dut.cnt_hits.value), int(dut.cnt_misses.value)
    dut._log.info(f"{n} requests in {cycle} cycles: {hits} hits, {miss_cnt} misses "
                  f"(model {model.hits}, {model.misses})")
    assert (hits, miss_cnt) == (model.hits, model.misses)


# corners: one set, one way, one record per line, one outstanding miss, a deep queue
CONFIGS = {
    "s4w2r2": dict(REC_BITS=32, LINE_RECS=2, SETS=4, WAYS=2, PEND=8, MSHR=4, USER_W=5, STALL_SEED=0),
    "s8w1r1-mshr1": dict(REC_BITS=16, LINE_RECS=1, SETS=8, WAYS=1, PEND=4, MSHR=1, USER_W=3, STALL_SEED=0),
    "s1w4r4-stall": dict(REC_BITS=16, LINE_RECS=4, SETS=1, WAYS=4, PEND=16, MSHR=8, USER_W=4, STALL_SEED=9),
    "s1w1r1": dict(REC_BITS=8, LINE_RECS=1, SETS=1, WAYS=1, PEND=2, MSHR=2, USER_W=1, STALL_SEED=0),
    "s16w4r1": dict(REC_BITS=64, LINE_RECS=1, SETS=16, WAYS=4, PEND=64, MSHR=16, USER_W=7, STALL_SEED=3),
}


@sim.each_simulator()
@pytest.mark.parametrize("name", CONFIGS)
def test_l1(name, simulator):
    cfg = CONFIGS[name]
    sim.run(sim=simulator, toplevel="tni_l1", modules=sim.rtl_closure("tni_l1"),
            test_module="tb.blocks.test_l1", parameters={"ADDR_W": ADDR_W, **cfg},
            build_id=f"tni_l1-{name}", extra_env={"SEED": SEED, **cfg})
