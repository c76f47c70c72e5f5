# SPDX-License-Identifier: MIT
"""Every formal proof (tb/formal/run.py), and planted bugs
each of them must catch: a proof that cannot fail proves nothing."""
from __future__ import annotations

import shutil

import pytest

from tb.formal import run

pytestmark = pytest.mark.skipif(not all(shutil.which(b) for b in ("yosys", "yosys-smtbmc", "z3")),
                                reason="yosys, yosys-smtbmc or z3 missing")
PROOFS = {p.name: p for p in run.PROOFS}


@pytest.mark.parametrize("name", [p.name for p in run.PROOFS])
def test_proof_holds(name, tmp_path):
    r = run.prove(PROOFS[name], out=tmp_path)
    assert r["ok"], r


# (proof, (module, correct text, planted bug), the check that must fail)
MUTANTS = [
    ("skid", ("tni_skid", "tmp_valid_next = 1'b0;", "tmp_valid_next = tmp_valid_reg;"), "base"),
    ("stage", ("tni_stage", "assign s_ready = !valid_q || m_ready;", "assign s_ready = 1'b1;"), "base"),
    ("fifo", ("tni_fifo", "assign s_ready = !full;", "assign s_ready = 1'b1;"), "base"),
    # the rotation stops: the input after the last winner is starved
    ("arb", ("tni_arb", "        last <= grant;", "        last <= last;"), "base"),
    # a refused grant is not held: the output breaks the rule
    ("arb", ("tni_arb", "wire          keep  = HOLD != 0 && locked;", "wire          keep  = 1'b0;"), "base"),
    # the priority class ignored: a fresh grant passes a FIRST input that waits
    ("arb_first", ("tni_arb", "(pass == 1 || fm[c[IW-1:0]])", "1'b1"), "base"),
    ("pipe", ("tni_pipe", "    assign s_ready    = advance;", "    assign s_ready    = 1'b1;"), "base"),
    ("stack_next_d3", ("tni_stack_next", "            n_ovf = 1'b1;", "            n_ovf = ovf;"), "base"),
    ("stack_next_d2", ("tni_stack_next", "            n_sp = sp + 1'b1;", "            n_sp = sp;"), "base"),
    # a response routed by the request being granted now, not by the order queue
    ("mem_arb", ("tni_mem_arb", "1'b1} << head) : {N{1'b0}};", "1'b1} << idx) : {N{1'b0}};"), "base"),
    # a hit reads the victim way, not the way that hit
    ("l1", ("tni_l1", "w_way     <= hit ? hit_way : vict;", "w_way     <= vict;"), "base"),
    # hits pass misses: a hit to a line whose fill is on its way reads the array before the fill
    ("l1_ooo", ("tni_l1", "assign way_pend[gw] = fw && w_way == WI || pcnt[{set, WI}] != {CB{1'b0}};",
                "assign way_pend[gw] = fw && w_way == WI;"), "base"),
    # a fill ends its line's wait although the way was allocated again since (found in
    # a car frame through the RTL before this proof's MSHR was 4)
    ("l1_ooo", ("tni_l1", "pcnt[pl] + 1'b1 : pcnt[pl] - 1'b1;", "pcnt[pl] + 1'b1 : {CB{1'b0}};"), "base"),
    # the stall LFSR as it was: a shown, refused beat could be hidden again
    ("fifo_stall", ("tni_fifo", "assign hide = !shown && ", "assign hide = "), "base"),
]


@pytest.mark.parametrize("name, mutate, fails", MUTANTS, ids=[f"{m[0]}-{i}" for i, m in enumerate(MUTANTS)])
def test_planted_bug_is_caught(name, mutate, fails, tmp_path):
    r = run.prove(PROOFS[name], mutate=mutate, out=tmp_path)
    assert not r[fails]["ok"], f"{name}: the planted bug {mutate[2]!r} was not caught: {r}"
