# SPDX-License-Identifier: MIT
"""The short stack (tni_stack_pop feeding tni_stack_next, tb/hdl/tni_stack_tb.v)
against the model's stack (model/traverse.py _Stack), exhaustively in a 4-bit
format (EXP_W 2, MAN_W 1: every code, zeros, subnormals read as zero,
infinities and NaNs) for STACK_DEPTH 1, 2 and 3: every stack pointer, every
code in every entry below it (entries above it random: ignored by a pop, kept),
then a pop at every tmax code, two pushes and a pass that does neither.  A pop
must find the model's entry, node and entry count and leave its stack pointer;
a push must leave the model's entries, pointer and overflow flag (a full stack
drops its oldest entry)."""
from __future__ import annotations

import itertools
import os
import random

import cocotb
import numpy as np
import pytest
from cocotb.triggers import Timer

from model.fp import Format, decode
from model.traverse import _Stack
from tb.common import sim
from tb.common.stream import SEED

EXP_W, MAN_W = 2, 1
FMT = Format(EXP_W, MAN_W)
W = FMT.width
CODES = range(1 << W)


def cases(depth: int, rng: random.Random):
    """(sn nodes, se codes, sp, ovf) for every pointer and every code below it."""
    for sp in range(depth + 1):
        for below in itertools.product(CODES, repeat=sp):
            codes = list(below) + [rng.randrange(1 << W) for _ in range(depth - sp)]
            nodes = [rng.getrandbits(31) for _ in range(depth)]
            yield nodes, codes, sp, rng.random() < 0.5


def pack(vals, bits: int) -> int:
    return sum(v << (k * bits) for k, v in enumerate(vals))


def unpack(x: int, bits: int, n: int) -> list[int]:
    return [(x >> (k * bits)) & ((1 << bits) - 1) for k in range(n)]


def model_stack(depth: int, rows, entry_of) -> _Stack:
    s = _Stack(depth, len(rows))
    for i, (nodes, codes, sp, ovf) in enumerate(rows):
        s.node[i] = nodes
        s.entry[i] = entry_of(codes)
        s.sp[i] = sp
        s.ovf[i] = ovf
    return s


@cocotb.test()
async def stack(dut):
    depth = int(os.environ["DEPTH"])
    rng = random.Random(SEED)
    stacks = list(cases(depth, rng))
    # the passes: (stack index, op, tmax code, push node, push entry code)
    passes = []
    for i in range(len(stacks)):
        passes += [(i, "pop", t, 0, 0) for t in CODES]
        passes += [(i, "push", rng.randrange(1 << W), rng.getrandbits(31), rng.randrange(1 << W)) for _ in range(2)]
        passes.append((i, "none", rng.randrange(1 << W), 0, 0))
    got = []
    for i, op, t, pn, pe in passes:
        nodes, codes, sp, ovf = stacks[i]
        dut.sn.value = pack(nodes, 32)
        dut.se.value = pack(codes, W)
        dut.sp.value = sp
        dut.ovf.value = int(ovf)
        dut.tmax.value = t
        dut.push.value = int(op == "push")
        dut.pop.value = int(op == "pop")
        dut.push_node.value = pn
        dut.push_entry.value = pe
        await Timer(1, unit="ns")
        got.append((int(dut.found.value), int(dut.node.value), int(dut.npop.value),
                    unpack(int(dut.n_sn.value), 32, depth), unpack(int(dut.n_se.value), W, depth),
                    int(dut.n_sp.value), int(dut.n_ovf.value)))
    # the model, vectorised over each kind of pass
    checked = 0
    for op in ("pop", "push", "none"):
        sel = [k for k, p in enumerate(passes) if p[1] == op]
        rows = [stacks[passes[k][0]] for k in sel]
        if op == "pop":
            s = model_stack(depth, rows, lambda c: decode(np.array(c), FMT))
            tmax = decode(np.array([passes[k][2] for k in sel]), FMT)
            found, node, npop = s.pop(np.arange(len(sel)), tmax)
        else:
            # a push moves entries and never compares them: the model carries the codes
            s = model_stack(depth, rows, lambda c: np.array(c, dtype=float))
            if op == "push":
                s.push(np.arange(len(sel)), np.array([passes[k][3] for k in sel]),
                       np.array([passes[k][4] for k in sel], dtype=float))
        for j, k in enumerate(sel):
            g_found, g_node, g_npop, g_sn, g_se, g_sp, g_ovf = got[k]
            nodes, codes, sp, ovf = rows[j]
            what = f"DEPTH {depth}, {op} on sp {sp}, entries {codes}, tmax code {passes[k][2]}"
            if op == "pop":
                assert (g_found, g_npop) == (bool(found[j]), int(npop[j])), f"{what}: found, npop"
                if found[j]:
                    assert g_node == int(node[j]), f"{what}: node"
                assert (g_sn, g_se, g_sp, g_ovf) == (nodes, codes, int(s.sp[j]), int(ovf)), f"{what}: next state"
            else:
                want = (list(s.node[j]), [int(e) for e in s.entry[j]], int(s.sp[j]), int(s.ovf[j]))
                assert (g_sn, g_se, g_sp, g_ovf) == want, f"{what}: next state {(g_sn, g_se, g_sp, g_ovf)}, want {want}"
            checked += 1
    dut._log.info(f"DEPTH {depth}: {len(stacks)} stacks, {checked} passes equal to the model")


@sim.each_simulator()
@pytest.mark.parametrize("depth", [1, 2, 3])
def test_stack_exhaustive(depth, simulator):
    sim.run(sim=simulator, toplevel="tni_stack_tb", modules=sim.rtl_closure("tni_stack_tb"),
            test_module="tb.blocks.test_stack", parameters={"EXP_W": EXP_W, "MAN_W": MAN_W, "DEPTH": depth},
            build_id=f"tni_stack_tb-d{depth}", extra_env={"SEED": SEED, "DEPTH": depth})
