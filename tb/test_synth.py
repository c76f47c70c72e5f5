# SPDX-License-Identifier: MIT
"""The flow of synth/synth.py and synth/sta.py: a whole unit's register arrays
counted as storage bits (exactly what the RTL declares), the rest mapped onto
the real library; one small unit timed with OpenSTA; the register arrays'
timing view (synth/rfmodel.py) against the same array in flip-flops; the FO4
measurement; the one-line error without ../shared/liberty."""
from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "synth"))
import libs  # noqa: E402
import sta  # noqa: E402
import synth  # noqa: E402

needs_lib = pytest.mark.skipif(not libs.available(), reason="../shared/liberty not available")
needs_sta = pytest.mark.skipif(not shutil.which("sta") or not shutil.which("yosys"),
                               reason="yosys or OpenSTA not available")

DUMP = r"""module \top
  cell \mid \a
  cell \mid \b
  cell $mem_v2 \m0
    parameter \SIZE 4
    parameter \WIDTH 3
end
module \mid
  cell \leaf \x
end
module \leaf
  cell $mem_v2 \m
    parameter \SIZE 8
    parameter \WIDTH 5
end
"""


def test_memory_bits_counts_every_instance():
    # top: 4x3; two mids, each one leaf of 8x5
    assert synth.memory_bits(DUMP, "top") == 12 + 2 * 40


def trv1_storage_bits(exp_w: int, man_w: int, slots: int, depth: int) -> int:
    """Bits of the single-pipeline TRV's register arrays (tni_trv and
    tni_step_single), from their declarations."""
    w = exp_w + man_w + 1
    sw = max(1, (slots - 1).bit_length())
    pw = depth.bit_length()
    slot = (32 + 1 + 1 + 6 + 4 * 3 * w + 2 * w + 1 + 32 + 3 * w   # ray, hit record
            + 32 * depth + w * depth + pw + 1                       # short stack
            + 1 + 32 + 32 + 1 + 1 + 2 * w                           # first, child, parent, hits
            + 32 + 2 + 1 + 32 + 1 + 32 + 17)                        # continuation, job
    tok = sw + 32 + 2 + 1 + 32
    res = 33 + 3 * w + sw
    job = 11 * w + 57 + sw
    hit = 65 + 3 * w
    return slots * slot + slots * (tok + res + job) + 2 * 4 * hit      # two hit queues


@pytest.mark.skipif(not shutil.which("yosys"), reason="yosys not available")
def test_kept_modules_stay_after_flattening(tmp_path):
    """keep_hierarchy_cmd reaches the modules hierarchy derives for their
    parameters (both of yosys's names for them) and the plain ones; flatten then
    leaves exactly those as cells of their own."""
    (tmp_path / "t.v").write_text(
        "module kept #(parameter W = 4, parameter V = 1) (input [W-1:0] a, output [W-1:0] y);\n"
        "  assign y = a + V;\nendmodule\n"
        "module kept2 #(parameter W = 4) (input [W-1:0] a, output [W-1:0] y);\n"
        "  assign y = ~a;\nendmodule\n"
        "module kept3 (input [7:0] a, output [7:0] y);\n  assign y = a ^ 8'h5a;\nendmodule\n"
        "module gone (input [7:0] a, output [7:0] y);\n  assign y = a - 8'd1;\nendmodule\n"
        "module top (input [7:0] a, output [7:0] y, z, w, v);\n"
        "  kept #(.W(8), .V(3)) u1 (.a(a), .y(y));\n  kept2 #(.W(8)) u2 (.a(a), .y(z));\n"
        "  kept3 u3 (.a(a), .y(w));\n  gone u4 (.a(a), .y(v));\nendmodule\n")
    script = (f"read_verilog {tmp_path / 't.v'}\nhierarchy -top top\n"
              f"{synth.keep_hierarchy_cmd(['kept', 'kept2', 'kept3'])}\n"
              f"flatten\nopt_clean\ntee -o {tmp_path / 'ls.txt'} ls\n")
    (tmp_path / "t.ys").write_text(script)
    subprocess.run([synth.yosys_bin(), "-q", "-s", str(tmp_path / "t.ys")], check=True,
                   capture_output=True)
    mods = (tmp_path / "ls.txt").read_text()
    assert re.search(r"\$paramod\$\w+\\kept\b", mods)      # the hashed name
    assert "$paramod\\kept2\\W=" in mods and "kept3" in mods and "gone" not in mods


@needs_lib
@pytest.mark.skipif(not shutil.which("yosys"), reason="yosys not available")
def test_whole_trv_storage_and_logic(monkeypatch, tmp_path):
    # a 4-slot build with a 2-stage box test (the default's 128 slots take a quarter
    # of an hour to map; the storage does not depend on the box test's depth)
    monkeypatch.setattr(synth, "OUT", tmp_path)
    monkeypatch.setitem(synth.UNITS, "trv_single_s4", ("tni_trv", {"ARCH": 1, "SLOTS": 4}))
    monkeypatch.setattr(synth, "WHOLE", synth.WHOLE | {"trv_single_s4"})
    r = synth.synth_one("trv_single_s4", (5, 10), None, False, run_sta=False, params={"BOX_STAGES": 2})
    assert r["params"] == {"BOX_STAGES": 2} and (tmp_path / "trv_single_s4-5-10-box_stages2.tni_trv.v").exists()
    assert r["storage_bits"] == trv1_storage_bits(5, 10, 4, 8)
    assert r["logic_nand2"] > 10000 and r["flip_flops"] > 0
    # flip-flops are the library's: at least one DFF_X1 each, and inside the area
    assert r["ff_um2"] >= r["flip_flops"] * 4.522 - 0.1 and r["logic_um2"] > 0
    assert abs(r["area_um2"] - r["logic_um2"] - r["ff_um2"]) < 0.5
    assert r["storage_sram_um2"] == pytest.approx(r["storage_bits"] * 0.346 * 1.5, abs=0.06)   # rounded to 0.1


def test_missing_library_is_one_line(monkeypatch, tmp_path):
    monkeypatch.setattr(libs, "LIBERTY_DIR", tmp_path / "none")
    with pytest.raises(libs.LibraryMissing) as e:
        libs.liberty("nangate45")
    assert "\n" not in str(e.value) and "nangate45_typ.lib.gz" in str(e.value)
    with pytest.raises(SystemExit, match="LIB='tsmc28'"):
        libs.get("tsmc28")


@needs_lib
@needs_sta
def test_fo4_is_an_inverter_delay(tmp_path):
    # textbook FO4 in 45 nm is some 15-30 ps; the 130 nm library is several times slower
    f45, f130 = sta.fo4_ns("nangate45", tmp_path), sta.fo4_ns("sky130hd", tmp_path)
    assert 0.010 < f45 < 0.040 and 2.0 < f130 / f45 < 8.0


@needs_lib
@needs_sta
def test_one_unit_timed():
    """tni_fp_minmax with one stage: every group has a path, the worst slack is
    the clock period less the critical path, and a slower clock only adds slack."""
    fast = synth.synth_one("tni_fp_minmax", (5, 10), 1, True, "nangate45", synth.CLOCK_MHZ)
    t = fast["timing"]
    assert {g for g in sta.GROUPS if t[g]} >= {"reg_to_reg", "in_to_reg", "reg_to_out"}
    assert t["in_to_reg"]["start"].startswith("s_") and t["reg_to_out"]["end"].startswith(("m_", "s_"))
    assert t["worst_slack_ns"] == pytest.approx(2.0 - t["min_period_ns"], abs=1e-3)
    assert 0.2 < t["min_period_ns"] < 5.0 and fast["flip_flops"] > 0
    slow = synth.synth_one("tni_fp_minmax", (5, 10), 1, True, "nangate45", 100.0)
    assert slow["timing"]["worst_slack_ns"] > t["worst_slack_ns"] + 5.0


def _yosys(script: str, tmp_path: Path) -> str:
    p = subprocess.run([synth.yosys_bin(), "-p", script], capture_output=True, text=True,
                       cwd=tmp_path, timeout=300)
    assert p.returncode == 0, p.stdout[-2000:] + p.stderr[-2000:]
    return p.stdout


@pytest.mark.skipif(not shutil.which("yosys"), reason="yosys not available")
@pytest.mark.parametrize("width", [1, 5, 28, 49])
def test_kogge_stone_map_is_an_adder(width, tmp_path):
    """synth/lcu_ks.v, the flow's carry chains: proved by SAT equal to yosys's own
    map on an add with carry-in, a subtract and both compares; and it is the map used."""
    (tmp_path / "t.v").write_text(f"""module t(input [{width-1}:0] a, b, input c,
        output [{width}:0] y, output [{width-1}:0] d, output lt, ge);
      assign y = a + b + c; assign d = a - b; assign lt = a < b; assign ge = $signed(a) >= $signed(b);
    endmodule
    """)
    out = _yosys(f"""read_verilog t.v; synth -flatten -top t; rename t gold; design -stash g
        read_verilog t.v; synth -flatten -top t -run begin:fine
        techmap -map {synth.ADDER_MAPS['ks']} -map +/techmap.v; opt -fast; abc; rename t ks
        design -copy-from g -as gold gold
        miter -equiv -flatten -make_outputs gold ks m; sat -verify -prove trigger 0 m""", tmp_path)
    assert "SUCCESS!" in out
    assert "Using template $paramod\\_80_lcu_ks" in out    # ... and the ks side used the map


@pytest.mark.skipif(not shutil.which("yosys"), reason="yosys not available")
@pytest.mark.parametrize("keep", [0, 1])
def test_keep_copies_survive_the_flow(keep, tmp_path):
    """Two tni_preg KEEP copies of one register stay two through synth/synth.py's
    steps; without KEEP yosys merges them into one."""
    (tmp_path / "t.v").write_text(f"""module t(input clk, en, input [7:0] a, output [7:0] y0, y1);
      wire [15:0] q;
      tni_preg #(.WIDTH(16), .KEEP({keep})) u (.clk(clk), .en(en), .d({{a, a}}), .q(q));
      assign y0 = q[7:0] + 8'd3; assign y1 = q[15:8] ^ 8'h5a;
    endmodule
    """)
    keep_cmd = next(ln for ln in synth.FLOW_PREAMBLE.splitlines() if ln.startswith("setattr"))
    out = _yosys(f"""read_verilog t.v {ROOT / 'rtl' / 'common' / 'tni_preg.v'}; hierarchy -top t
        proc; {keep_cmd}; synth -flatten -top t; stat""", tmp_path)
    ffs = sum(int(n) for n in re.findall(r"\$_DFFE?_\w+\s+(\d+)", out.split("Printing statistics")[-1]))
    assert ffs == (16 if keep else 8)


RF_USER = """module rf_user (input wire clk, input wire we, input wire [4:0] wa, input wire [4:0] off,
                input wire [15:0] wd, input wire [4:0] ra, input wire [15:0] cmp,
                output reg hit, output reg [15:0] sum);
reg [15:0] m [0:31];
reg [4:0] wa_q, ra_q;
reg we_q;
reg [15:0] wd_q;
always @(posedge clk) begin
    wa_q <= wa; ra_q <= ra; we_q <= we; wd_q <= wd;
    if (we_q) m[wa_q + off] <= wd_q ^ cmp;
    sum <= m[ra_q + off] + cmp;
    hit <= m[ra_q ^ off] == cmp;
end
endmodule
"""


@needs_lib
@needs_sta
def test_register_file_view_times_like_flip_flops(tmp_path, monkeypatch):
    """synth/rfmodel.py: a register array with logic on both sides of it, timed
    through its macro view, is within 10% of the same array built of the
    library's flip-flops and muxes (and not faster by more than 2%); the view has
    a read port and a write port, and the worst path starts at a register."""
    import rfmodel
    monkeypatch.setattr(synth, "OUT", tmp_path)
    v = tmp_path / "rf_user.v"
    v.write_text(RF_USER)
    flops = synth.run_flow("flops", f"read_verilog {v}", "rf_user",
                           f"synth -flatten -top rf_user -run begin:fine\n{synth.fine_steps('rf_user')}",
                           "nangate45", synth.CLOCK_MHZ)
    t_ff = sta.paths("nangate45", flops, "rf_user", 1e3 / synth.CLOCK_MHZ, True)
    macro = synth.run_flow("macro", f"read_verilog {v}\nread_verilog -lib {rfmodel.cells_verilog(tmp_path)}",
                           "rf_user", f"""synth -flatten -top rf_user -run begin:fine
techmap -map {rfmodel.map_verilog(tmp_path)} t:$mem_v2
{synth.fine_steps('rf_user')}""", "nangate45", synth.CLOCK_MHZ)
    shapes = rfmodel.rename_cells(macro)
    assert {k for k, _, _ in shapes} == {"R", "W"} and {(a, w) for _, a, w in shapes} == {(5, 16)}
    lib, rows = rfmodel.liberty("nangate45", synth.CLOCK_MHZ, shapes, tmp_path, progress=lambda s: None)
    t_rf = sta.paths("nangate45", macro, "rf_user", 1e3 / synth.CLOCK_MHZ, True, extra_libs=(lib,))
    assert 0.98 < t_rf["min_period_ns"] / t_ff["min_period_ns"] < 1.10
    # the worst path reads the array: from the address register, as in flip-flops
    assert t_rf["reg_to_reg"]["start"].startswith("ra_q") and t_ff["reg_to_reg"]["start"].startswith("ra_q")
    assert all(r["slice"]["wsetup"] > 0.1 and r["slice"]["read"] > 0.1 for r in rows)


def test_set_defaults_takes_numbers_and_macro_calls():
    src = ("module m #(\n    parameter IST_STAGES = `TNI_IST_STAGES(TRI_TEST),\n"
           "    parameter BOX_STAGES = `TNI_BOX_STAGES,\n    parameter EXP_W = 8\n) ();\nendmodule\n")
    out = synth.set_defaults(src, {"IST_STAGES": 12, "BOX_STAGES": 5, "EXP_W": 5}, "m.v")
    assert "parameter IST_STAGES = 12,\n" in out and "parameter BOX_STAGES = 5,\n" in out
    assert "parameter EXP_W = 5\n" in out
    with pytest.raises(SystemExit, match="m.v has no parameter SLOTS"):
        synth.set_defaults(src, {"SLOTS": 4}, "m.v")


@pytest.mark.parametrize("least,start", [(1, 3), (7, 7), (3, 7), (9, 7), (20, 30), (29, 30), (31, 30)])
def test_precision_search_finds_the_least_depth(least, start):
    import precision
    calls = []

    def probe(s):
        calls.append(s)
        return s >= least
    best, seen = precision.search(probe, start)
    assert best == least and len(calls) == len(set(calls)) == len(seen)
    # the answer is backed by a measured failure one stage shallower (or depth 1)
    assert seen[best] and (best == 1 or seen[best - 1] is False)
    assert len(calls) <= 2 + 2 * abs(start - least).bit_length() + 1


def test_precision_top_depths_are_checked():
    import precision
    fmts = [(8, 23), (5, 10)]
    assert precision.parse_top_depths("8/23=6/25,5/10=5/14", fmts, "") == {
        (8, 23): {"BOX_STAGES": 6, "IST_STAGES": 25}, (5, 10): {"BOX_STAGES": 5, "IST_STAGES": 14}}
    assert precision.parse_top_depths("", fmts, "") == {}
    for bad, msg in [("8/23=6", "is not FMT=BOX/IST"), ("8/23=0/25", "start at 1"),
                     ("8/15=6/20", "is not one of --formats"), ("8-23=6/25", "is not EXP/MAN")]:
        with pytest.raises(SystemExit, match=msg):
            precision.parse_top_depths(bad, fmts, "8/23,5/10")
