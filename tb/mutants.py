# SPDX-License-Identifier: MIT
"""The mutation table: bugs planted in the RTL, one at a time, and the check that
catches each, with how long it took.

    python -m tb.mutants [NAME ...] [--list]     (make mutants)

A simulation mutant runs one bench on a copy of rtl/ with the bug in it
(sim_build/mutants/<name>/rtl, through TNI_RTL, built apart through
TNI_SIM_BUILD); a formal mutant runs one proof of tb/formal on the mutated
module (the planted bugs of tb/formal/test_formal.py, which `make test` runs
too).  A mutant is caught when its check fails; the table names the check and
its first failing line.  Writes sim_build/mutants/report.md; exits non-zero
when a mutant survives.
"""
from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from tb.common.sim import RTL, rtl_sources  # noqa: E402
from tb.formal import run as formal  # noqa: E402
from tb.formal.test_formal import MUTANTS as FORMAL_MUTANTS  # noqa: E402

OUT = ROOT / "sim_build" / "mutants"


@dataclass(frozen=True)
class Mutant:
    name: str
    module: str
    old: str
    new: str
    check: str      # a pytest node id, or formal:<proof>
    what: str


SIM_MUTANTS = [
    Mutant("l1-no-forward", "tni_l1", "wire          fw = w_valid && w_alloc && w_set == set;",
           "wire          fw = 1'b0;", "tb/blocks/test_l1.py::test_l1[s4w2r2-verilator]",
           "a lookup behind an allocating W misses the allocation: a line fetched twice"),
    Mutant("l1-hit-victim-way", "tni_l1", "w_way     <= hit ? hit_way : vict;", "w_way     <= vict;",
           "tb/blocks/test_l1.py::test_l1[s4w2r2-verilator]", "a hit reads the victim way's line"),
    Mutant("stack-pop-lt", "tni_stack_pop", ".le(le[g]), .lt(unused_lt[g])", ".le(unused_lt[g]), .lt(le[g])",
           "tb/blocks/test_stack.py::test_stack_exhaustive[2-verilator]",
           "a pop skips an entry equal to tmax (< for <=)"),
    Mutant("fifo-full-ignored", "tni_fifo", "assign s_ready = !full;", "assign s_ready = 1'b1;",
           "tb/blocks/test_streams.py::test_stream_block[fifo2-verilator]",
           "a full FIFO still takes beats: one is overwritten"),
    Mutant("mem-arb-route-by-grant", "tni_mem_arb", "1'b1} << head) : {N{1'b0}};", "1'b1} << idx) : {N{1'b0}};",
           "tb/blocks/test_mem_arb.py::test_mem_arb[2-4-0-verilator]",
           "a response goes to the port granted now, not the one that asked"),
    Mutant("mem-arb-first-ignored", "tni_arb", "(pass == 1 || fm[c[IW-1:0]])", "1'b1",
           "tb/blocks/test_mem_arb.py::test_mem_arb[3-4-4-verilator]",
           "the memory port's priority class ignored: a node miss passes a waiting triangle miss"),
    Mutant("trv-a-no-hold", "tni_trv", "    a_wait <= a_valid && !a_ready;", "    a_wait <= 1'b0;",
           "tb/tni/test_tni.py::test_reset_mid_frame[two]",
           "stage A's choice changes while u_a0 refuses it (the bug fixed in 5c0aac4)"),
    Mutant("ist-any-hit-keeps-closest", "tni_ist", "(!bl_valid || (!m_any && closer))", "(!bl_valid || closer)",
           "tb/blocks/test_ist.py::test_ist[mt-8-23-verilator]",
           "an any-hit ray takes a later, closer hit instead of its first"),
    Mutant("ist-last-early", "tni_ist", "assign seq_last = idx == q_count - 1'b1;",
           "assign seq_last = idx == q_count - 17'd2;", "tb/blocks/test_ist.py::test_ist[mt-8-23-verilator]",
           "a job's last triangle is never requested"),
    Mutant("ist-lanes-share-a-best", "tni_ist", "wire                bl_valid = b_valid[m_lane];",
           "wire                bl_valid = b_valid[0];", "tb/blocks/test_ist.py::test_ist[mt-8-23-lanes2-verilator]",
           "lanes: the accept stage weighs a lane's triangle against another lane's job's best"),
    Mutant("trv-new-ray-busy-slot", "tni_trv", "        {have_free, free_slot} <= next_f1;",
           "        {have_free, free_slot} <= next_f0;", "tb/tni/test_tni.py::test_random_scene[t1-d1-s4-two]",
           "after a new ray the next one may be given the same slot"),
    Mutant("trv-box-tmax-rounded-down", "tni_trv", "u_bt (.x(a1_t), .rm(RM_RUP), .y(a1_bt));",
           "u_bt (.x(a1_t), .rm(RM_RDN), .y(a1_bt));",
           "tb/tni/test_tni.py::test_box_tmax_rounds_up_into_the_box_format",
           "a box format apart: the hit's t rounds down into it as the box tests' tmax, culling a box "
           "the hit reaches"),
    Mutant("packed-node-full-stride", "tni_step_two",
           "(a_tok[TK_NODE +: TK_NODE_BITS] << $clog2(NODE_BITS / 8))",
           "(a_tok[TK_NODE +: TK_NODE_BITS] << $clog2(TNI_TWO_NODE_WORDS * 4))",
           "tb/tni/test_tni.py::test_packed_storage[box-5-10-tri-8-15-two]",
           "packed storage: a node's address steps by the full 64 bytes, reading the wrong 32-byte nodes"),
    Mutant("packed-tri-full-stride", "tni_ist", "(prim << $clog2(TRI_BITS / 8))",
           "(prim << $clog2(TNI_TRIANGLE_WORDS * 4))",
           "tb/tni/test_tni.py::test_packed_storage[box-5-10-tri-8-15-two]",
           "packed storage: a triangle's address steps by the full 64 bytes"),
    Mutant("qbox-step-doubled", "tni_qbox_dec", "{1'b0, e + m, sh[MAN_W-1:0]}",
           "{1'b0, e + m + 1'b1, sh[MAN_W-1:0]}", "tb/tni/test_tni.py::test_quantized_nodes[box-8-15-q8]",
           "quantized nodes: a count decodes to twice its step (boxes too large: more box hits)"),
    Mutant("qbox-min-rounded-up", "tni_qbox_dec", ".rm((g / 3) % 2 == 0 ? RM_RDN : RM_RUP)",
           ".rm(RM_RUP)", "tb/tni/test_tni.py::test_quantized_nodes[box-5-10-q6]",
           "quantized nodes: the min planes round up, not down (boxes an ulp too small)"),
    Mutant("cvt-no-round-bit", "tni_fpc_cvt", "assign rbit = sig[CUTB-1];", "assign rbit = 1'b0;",
           "tb/fp/test_fp_units.py::test_fp_cvt[8-23-to-5-10-verilator]",
           "a format conversion drops its round bit: RNE and the directed modes round wrongly"),
]


def apply(module: str, old: str, new: str, dest: Path) -> Path:
    """A copy of rtl/ under dest with ``old`` replaced by ``new`` in module's file."""
    src = rtl_sources(module)[0]
    text = src.read_text()
    if text.count(old) != 1:
        raise SystemExit(f"mutants: {module}: the mutation's text occurs {text.count(old)} times in {src.name}")
    rtl = dest / "rtl"
    if rtl.exists():
        shutil.rmtree(rtl)
    shutil.copytree(RTL, rtl)
    (rtl / src.relative_to(RTL)).write_text(text.replace(old, new))
    return rtl


# what a failing run says, most telling first: an RTL assertion, a bench's, an error
_WHY = [re.compile(r"\S+\.v:\d+: Assertion failed in .*"), re.compile(r"AssertionError: .*"), re.compile(r"%Error: .*"),
        re.compile(r"Error: .*")]


def first_why(text: str) -> str:
    for pat in _WHY:
        m = pat.search(text)
        if m:
            return m.group(0).strip()
    return ""


def run_sim(m: Mutant) -> dict:
    d = OUT / m.name
    rtl = apply(m.module, m.old, m.new, d)
    env = dict(os.environ, TNI_RTL=str(rtl), TNI_SIM_BUILD=str(d / "tb"))
    t0 = time.time()
    # the bench's own files (the T&I bench's simulator log) under d too
    r = subprocess.run([sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider",
                        "--basetemp", str(d / "tmp"), m.check], cwd=ROOT, env=env, capture_output=True, text=True)
    secs = time.time() - t0
    out = r.stdout + r.stderr
    logs = "".join(p.read_text(errors="replace") for p in sorted(d.rglob("sim.log")))
    why = first_why(logs + "\n" + out)
    (d / "pytest.log").write_text(out)
    if r.returncode == 5 or "no tests ran" in out or "not found" in out and "ERROR" in out:
        raise SystemExit(f"mutants: {m.name}: {m.check} collected no test (log {d / 'pytest.log'})")
    return {"caught": r.returncode != 0, "why": why[:140], "seconds": secs}


def run_formal(name: str, mutate: tuple[str, str, str], fails: str) -> dict:
    d = OUT / f"formal-{name}"
    t0 = time.time()
    r = formal.prove({p.name: p for p in formal.PROOFS}[name], mutate=mutate, out=d)
    return {"caught": not r[fails]["ok"], "why": f"{fails}: {r[fails]['why']}"[:140], "seconds": time.time() - t0}


def all_mutants() -> list[tuple[str, str, str, object]]:
    """(name, module, check, how to run it) of every mutant, simulation first."""
    out = [(m.name, m.module, m.check, m) for m in SIM_MUTANTS]
    for i, (proof, mutate, fails) in enumerate(FORMAL_MUTANTS):
        out.append((f"formal-{proof}-{i}", mutate[0], f"formal:{proof}", (proof, mutate, fails)))
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="mutants")
    ap.add_argument("names", nargs="*")
    ap.add_argument("--list", action="store_true")
    a = ap.parse_args(argv)
    todo = all_mutants()
    if a.list:
        for name, module, check, _ in todo:
            print(f"{name:<28} {module:<16} {check}")
        return 0
    known = {t[0] for t in todo}
    for n in a.names:
        if n not in known:
            raise SystemExit(f"mutants: unknown mutant {n!r} (--list names them)")
    if a.names:
        todo = [t for t in todo if t[0] in a.names]
    OUT.mkdir(parents=True, exist_ok=True)
    rows = []
    print(f"{'mutant':<28} {'module':<15} {'caught':<7} {'s':>5}  by")
    for name, module, check, how in todo:
        r = run_sim(how) if isinstance(how, Mutant) else run_formal(*how)
        rows.append((name, module, check, r, how.what if isinstance(how, Mutant) else how[1][2]))
        print(f"{name:<28} {module:<15} {'yes' if r['caught'] else 'NO':<7} {r['seconds']:5.0f}  "
              f"{check}: {r['why']}", flush=True)
    lines = ["# Planted bugs and the checks that catch them", "",
             "| mutant | module | the bug | check | caught | seconds | first failing line |",
             "|---|---|---|---|---|---|---|"]
    for name, module, check, r, what in rows:
        what = str(what).replace("|", "\\|")
        lines.append(f"| {name} | {module} | {what} | `{check}` | {'yes' if r['caught'] else '**no**'} | "
                     f"{r['seconds']:.0f} | {r['why'].replace('|', '/')} |")
    (OUT / "report.md").write_text("\n".join(lines) + "\n")
    survived = [r[0] for r in rows if not r[3]["caught"]]
    print(f"{len(rows) - len(survived)} of {len(rows)} mutants caught; report {OUT / 'report.md'}")
    return 1 if survived else 0


if __name__ == "__main__":
    sys.exit(main())
