# SPDX-License-Identifier: MIT
"""Stream driving for cocotb benches: random idle on the input, random
backpressure on the output, both in one coroutine on the falling clock edge.

All unit outputs and s_ready are registered, so values read at the falling edge
are the ones the next rising edge acts on: a beat moves iff valid && ready there.
"""
from __future__ import annotations

import os
import random

import cocotb
from cocotb.clock import Clock
from cocotb.triggers import FallingEdge, RisingEdge

from tb.common.sim import PERIOD_NS

SEED = int(os.environ.get("SEED", "1"))
# random vectors per unit-bench run: `make test` uses these, `make test-long`
# raises them to 100,000 (Verilator) and 10,000 (Icarus) through the environment
VECTORS = {"icarus": int(os.environ.get("N_ICARUS", "4000")),
           "verilator": int(os.environ.get("N_VERILATOR", "20000"))}
# formats of the unit benches' random runs: the widest and the narrowest; with
# TNI_ALL_FORMATS=1 (make test-long) also 8/15
FORMATS = [(8, 23), (5, 10)] + ([(8, 15)] if os.environ.get("TNI_ALL_FORMATS") == "1" else [])


async def reset(dut, cycles: int = 3, zero=("s_valid", "m_ready"), after: int = 1):
    """Start the 2 ns clock, hold rst for `cycles` edges with the inputs named in
    `zero` at 0, release it and wait `after` more edges."""
    cocotb.start_soon(Clock(dut.clk, PERIOD_NS, unit="ns").start())
    dut.rst.value = 1
    for name in zero:
        getattr(dut, name).value = 0
    for _ in range(cycles):
        await RisingEdge(dut.clk)
    dut.rst.value = 0
    for _ in range(after):
        await RisingEdge(dut.clk)


class RuleCheck:
    """The valid/ready rule on one output stream, sampled once per cycle where the
    bench decides ready: once valid is high, valid and data hold until the
    transfer.  `breaks` counts the cycles that break it."""

    def __init__(self, name: str):
        self.name = name
        self.breaks = 0
        self.first = None
        self._waiting = None       # data of a refused beat

    def sample(self, cycle: int, valid: bool, ready: bool, data) -> None:
        if self._waiting is not None and (not valid or data != self._waiting):
            self.breaks += 1
            if self.first is None:
                self.first = (f"{self.name}: cycle {cycle}: "
                              + (f"data {data} replaced {self._waiting}" if valid else "valid dropped")
                              + " while valid was high and ready low")
        self._waiting = data if valid and not ready else None

    def check(self) -> None:
        assert self.breaks == 0, f"valid/ready rule broken {self.breaks} times; first {self.first}"


async def stream(dut, inputs: list[dict], outputs: list[str], idle: float = 0.0,
                 stall: float = 0.0, seed: int = SEED, max_cycles: int | None = None):
    """Send every input beat (a dict of signal name -> int), collect as many output
    beats (tuples of the named outputs, as ints), and check the valid/ready rule
    on the output.  Returns (beats, stats)."""
    rng = random.Random(seed)
    n = len(inputs)
    got = []
    i = 0
    cycles = 0
    first_in = last_in = None
    sig_out = [getattr(dut, s) for s in outputs]
    limit = max_cycles or (20 * n + 1000)
    held = False
    rule = RuleCheck("m")
    while len(got) < n:
        await FallingEdge(dut.clk)
        cycles += 1
        if cycles > limit:
            raise TimeoutError(f"stream: {len(got)} of {n} results after {cycles} cycles")
        # output side
        ready = rng.random() >= stall
        dut.m_ready.value = int(ready)
        valid = dut.m_valid.value == 1
        beat = tuple(int(s.value) for s in sig_out) if valid else None
        rule.sample(cycles, valid, ready, beat)
        if ready and valid:
            got.append(beat)
        # input side: a refused beat stays valid and unchanged (stream rule)
        if i < n and (held or rng.random() >= idle):
            for k, v in inputs[i].items():
                getattr(dut, k).value = v
            dut.s_valid.value = 1
            held = dut.s_ready.value != 1
            if not held:
                if first_in is None:
                    first_in = cycles
                last_in = cycles
                i += 1
        else:
            dut.s_valid.value = 0
    dut.s_valid.value = 0
    rule.check()
    return got, {"cycles": cycles, "accept_span": (last_in - first_in + 1) if n else 0}
