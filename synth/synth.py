# SPDX-License-Identifier: MIT
"""Area and timing on a real standard-cell library: yosys, ABC and OpenSTA.

    python synth/synth.py [--lib nangate45|sky130hd] [--units a,b] [--formats 8/23,5/10]
                          [--stages N] [--clock-mhz 500] [--no-sta]

For every unit and format: read the RTL, set parameters, `synth`, check there
are no latches, count flip-flops, map them onto the library's flip-flops
(`dfflibmap`), map the logic with ABC for the clock target (delay-driven mapping,
then ABC's buffering and gate sizing), and read the area with `stat -liberty`.
Registers the RTL marks tni_keep (tni_preg KEEP: copies of one register, one
per multiplier it feeds) get yosys's keep, so opt_merge does not fold the copies
back into one high-fan-out register.
The netlist is written for OpenSTA (synth/sta.py), which gives the critical
paths (--no-sta skips it).  Libraries: synth/libs.py (read from ../shared/liberty).

Reported per unit: cell area in um2 and in NAND2 equivalents (area / the
library's NAND2 X1 area), split into logic and flip-flops; the flip-flop count;
storage bits; the critical path and the Fmax at which it has zero slack.

Whole units (WHOLE: the TRVs, the L1s, the IST with its sequencer, the T&I unit)
keep their register arrays -- ray buffer, FIFOs, cache tags and data -- as
memories: they would be register files or SRAM macros, so they are reported as
storage bits with an SRAM area estimate (the library's stated bit cell plus
periphery overhead) and the area the same bits would take as the library's
flip-flops, never mixed into the logic area.  Their read and write ports are not
in the logic count; for timing each port is a macro whose delays synth/rfmodel.py
measures on the library.  Timed, these units are flattened below KEEP_HIERARCHY
(each distinct module of it mapped once, counted per instance) and mapped with
synth's full steps; area only (--no-sta), they keep their whole hierarchy and are
mapped the quick way, in minutes.  Writes sim_build/synth/report.json (--out)
and prints a table.
"""
from __future__ import annotations

import argparse
import hashlib
import json
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
from model.report import CLOCK_MHZ  # noqa: E402  (the default target)
from tb.common.sim import ist_stages_default, rtl_closure, rtl_default, rtl_sources  # noqa: E402

sys.path.insert(0, str(ROOT / "synth"))
import libs  # noqa: E402
import rfmodel  # noqa: E402
import sta  # noqa: E402

OUT = ROOT / "sim_build" / "synth"
# ABC ({D} is yosys's "-D period"): after the delay-driven mapping: buffer high fan-out nets and size the gates
# for the target (without it, X1 cells drive 64-bit selects and paths double)
ABC_SCRIPT = "+strash;&get,-n;&dch,-f;&nf,{D};&put;cleanup;buffer,-p;upsize,{D};dnsize,{D};stime,-p"
# ABC maps for this fraction of the clock period; OpenSTA times the netlist at the
# period itself.  ABC's delay model has no wires: its own estimate came out 11%
# below OpenSTA's on the 2-stage FP add (1.64 against 1.84 ns), and in the large
# flat IST a stage it mapped to 2.0 ns timed at 2.05.  0.88 until 2026-12-16
# night; at 0.82 the IST datapaths close 500 MHz (watertight 2.022 -> 1.935 ns,
# Moller-Trumbore 2.005 -> 1.952) for 0.2% more area.
ABC_MARGIN = ABC_MARGIN_DEFAULT = 0.82
# the carry chains of adders and compares ($lcu): ks maps them onto a Kogge-Stone
# tree (synth/lcu_ks.v), bk keeps yosys's own Brent-Kung map (about twice the depth;
# the flow's figures before 2026-12-16 evening)
ADDER_MAPS = {"ks": ROOT / "synth" / "lcu_ks.v", "bk": None}
ADDERS = "ks"
# after hierarchy: registers the RTL marks tni_keep (tni_preg KEEP) get yosys's
# keep, so that opt_merge leaves the copies apart
FLOW_PREAMBLE = """proc
setattr -set keep 1 a:tni_keep=1 %ci1 t:$dff t:$dffe %u %i"""

# unit -> (top module, extra parameters); the files are the modules the top
# instantiates (tb.common.sim.rtl_closure)
UNITS = {
    "tni_fp_add": ("tni_fp_add", {}),
    "tni_fp_mul": ("tni_fp_mul", {}),
    "tni_fp_rcp": ("tni_fp_rcp", {}),
    "tni_fp_minmax": ("tni_fp_minmax", {}),
    "tni_ray_aabb2": ("tni_ray_aabb2", {}),
    "tni_ray_aabb1": ("tni_ray_aabb1", {}),
    "tni_ist_dp_mt": ("tni_ist_dp", {"TRI_TEST": 0}),
    "tni_ist_dp_wt": ("tni_ist_dp", {"TRI_TEST": 1}),
    # whole units: the register arrays (ray buffer, FIFOs, cache tags and data)
    # stay memories, reported as storage bits; the rest is mapped as logic
    "tni_trv_two": ("tni_trv", {"ARCH": 0, "SLOTS": 128}),   # as in tni_top's default configuration
    "tni_trv_single": ("tni_trv", {"ARCH": 1, "SLOTS": 128}),
    "tni_trv_paper": ("tni_trv", {"ARCH": 2, "SLOTS": 128}),
    "tni_top_two": ("tni_top", {"ARCH": 0}),
    "tni_top_single": ("tni_top", {"ARCH": 1}),
    "tni_top_paper": ("tni_top", {"ARCH": 2}),
    # the system of issue 15: four default units and the shared L2 (tni_sys defaults)
    "tni_sys_4": ("tni_sys", {"N_CORE": 4}),
}
# the T&I unit's other blocks as tni_top instantiates them by default (the
# node L1's user bits are the two-AABB token, tni_bus_tok.vh: 64 + S2_BITS + 7)
UNITS.update({
    "tni_l1_node": ("tni_l1", {"REC_BITS": 512, "LINE_RECS": 1, "SETS": 64, "WAYS": 4, "PEND": 128,
                               "MSHR": 32, "USER_W": 72}),
    "tni_l1_tri": ("tni_l1", {"REC_BITS": 512, "LINE_RECS": 1, "SETS": 128, "WAYS": 4, "PEND": 128,
                              "MSHR": 32, "USER_W": 1}),
    "tni_ist_mt": ("tni_ist", {"TRI_TEST": 0, "TAG_W": 9}),
    "tni_ist_wt": ("tni_ist", {"TRI_TEST": 1, "TAG_W": 9}),
})
WHOLE = {"tni_trv_two", "tni_trv_single", "tni_trv_paper", "tni_top_two", "tni_top_single", "tni_top_paper",
         "tni_l1_node", "tni_l1_tri", "tni_ist_mt", "tni_ist_wt", "tni_sys_4"}
# in whole units, these modules keep their hierarchy (each distinct one mapped
# once); everything inside them, datapaths included, is flattened into them
# the datapaths too: each is mapped as a module of its own, as its datapath unit
# is, so that ABC's delay-driven mapping sees it alone rather than inside a
# TRV's control logic (flattened into the TRV, the box test's first stage came
# out at 2.148 ns; the box unit mapped alone meets 2 ns).  In the system
# (tni_sys) its units and the L2 are kept too: the N identical units map once
KEEP_HIERARCHY = ("tni_top", "tni_l2", "tni_trv", "tni_ist", "tni_l1", "tni_ray_aabb2", "tni_ray_aabb1",
                  "tni_ist_dp")
# the combinational cores the pipelined units are built of: their delays say
# where a pipeline needs its registers
CORES = ["tni_fpc_add", "tni_fpc_mul", "tni_fpc_rcp", "tni_fpc_sel", "tni_fpc_le", "tni_fpc_step",
         "tni_ray_box_c", "tni_tri_mt_c", "tni_tri_wt_c"]
UNITS.update({c: (c, {}) for c in CORES})
DEFAULT_UNITS = [u for u in UNITS if u not in WHOLE and u not in CORES]


def default_stages(unit: str) -> int | None:
    """The STAGES default of a pipelined unit's top module, as its RTL declares it."""
    top = UNITS[unit][0]
    src = rtl_sources(top)[0]
    m = re.search(r"\bparameter\s+STAGES\s*=\s*(?:(\d+)|`TNI_(\w+))", src.read_text())
    if not m:
        return None
    if m.group(1):
        return int(m.group(1))
    if m.group(2) == "IST_STAGES":   # `TNI_IST_STAGES(TRI_TEST)
        return ist_stages_default(UNITS[unit][1].get("TRI_TEST", 0) == 1)
    return rtl_default(m.group(2))


def yosys_bin():
    y = shutil.which("yosys")
    if not y:
        raise SystemExit("synth: yosys not found (make synth installs Debian's yosys)")
    return y


def memory_bits(dump: str, top: str) -> int:
    """Storage bits of a hierarchy from `dump` of its $mem_v2 and instance cells:
    WIDTH x SIZE of every memory, times the instances of the module holding it."""
    mods: dict[str, dict] = {top: {"mems": [], "inst": []}}
    cur, cell = mods[top], None     # a dump of one module has no module line
    for line in dump.splitlines():
        if line.startswith("module "):
            cur = mods.setdefault(line.split(None, 1)[1].lstrip("\\"), {"mems": [], "inst": []})
        elif line.startswith("  cell "):
            typ = line.split()[1].lstrip("\\")
            cell = {"type": typ}
            if typ == "$mem_v2":
                cur["mems"].append(cell)
            else:
                cur["inst"].append(typ)
        elif line.startswith("    parameter ") and cell is not None:
            _, name, val = line.split(None, 2)
            cell[name.lstrip("\\")] = int(val) if val.lstrip("-").isdigit() else val

    def bits(name: str) -> int:
        m = mods.get(name)
        if m is None:           # a module without memories or instances
            return 0
        return sum(c["WIDTH"] * c["SIZE"] for c in m["mems"]) + sum(bits(t) for t in m["inst"])
    if top not in mods:
        raise SystemExit(f"synth: no module {top} in the memory dump")
    return bits(top)


def module_base(name: str) -> str:
    """The module a yosys module name derives from: m for m, $paramod$<hash>\\m
    and $paramod\\m\\P=..."""
    name = name.lstrip("\\")
    return name.split("\\")[1] if name.startswith("$paramod") else name


def flow_tag() -> str:
    """The part of a run's file names the flow's own choices (above) set."""
    return ("" if ADDERS == "ks" else f"-{ADDERS}") + \
        ("" if ABC_MARGIN == ABC_MARGIN_DEFAULT else f"-m{ABC_MARGIN:g}")


def techmap_step() -> str:
    """yosys's generic techmap, given the adder map (ADDERS) first."""
    adder_map = ADDER_MAPS[ADDERS]
    return f"techmap -map {adder_map} -map +/techmap.v" if adder_map else "techmap"


def fine_steps(top: str) -> str:
    """synth's own steps from `fine` on, with techmap_step()."""
    return f"""opt -fast -full
memory_map
opt -full
{techmap_step()}
synth -top {top} -run fine:"""


def keep_hierarchy_cmd(mods) -> str:
    """The yosys command that keeps ``mods`` as modules of their own, to run
    after `hierarchy`: a module derived for its parameters ($paramod$<hash>\\m
    or $paramod\\m\\P=...) does not inherit an attribute set on the module it
    is derived from."""
    return "setattr -mod -set keep_hierarchy 1 " + " ".join(
        f"{m} $paramod*\\{m} $paramod\\{m}\\*" for m in mods)


def run_flow(tag: str, read: str, top: str, core: str, lib_name: str, clock_mhz: float) -> Path:
    """Run yosys: ``read`` (commands reading the design), the preamble, ``core``
    (generic synthesis), then the mapping onto the library for ``clock_mhz``.
    Writes OUT/tag.ff.txt (before mapping), .stat.txt, .log and the netlist,
    whose path it returns."""
    lib = libs.get(lib_name)
    lib_path = libs.liberty(lib_name)
    period_ps = int(round(1e6 / clock_mhz * ABC_MARGIN))   # ABC's target (above)
    load = 4 * libs.pin_capacitance(lib_path, lib.inv, "A")
    (OUT / f"{tag}.constr").write_text(f"set_driving_cell {lib.buf}\nset_load {load:.6f}\n")
    netlist = OUT / f"{tag}.netlist.v"
    lo, lo_pin, hi, hi_pin = lib.tie
    # a netlist OpenSTA reads: no undriven bits, constants from tie cells, and
    # no assignments between nets (insbuf), written after the area is read
    script = f"""
{read}
hierarchy -check -top {top}
{FLOW_PREAMBLE}
{core}
select -assert-none t:$dlatch t:$_DLATCH_*
tee -o {OUT / (tag + '.ff.txt')} stat -top {top}
rename -wire -suffix _reg t:$_*DFF*
dfflibmap -liberty {lib_path}
abc -liberty {lib_path} -constr {OUT / (tag + '.constr')} -D {period_ps} -script {ABC_SCRIPT}
setundef -zero
opt_clean -purge
hilomap -locell {lo} {lo_pin} -hicell {hi} {hi_pin}
tee -o {OUT / (tag + '.stat.txt')} stat -liberty {lib_path} -top {top}
insbuf -buf {lib.buf} {lib.buf_pins[0]} {lib.buf_pins[1]}
opt_clean -purge
write_verilog -noattr -noexpr -nohex -nodec {netlist}
"""
    (OUT / f"{tag}.ys").write_text(script)
    r = subprocess.run([yosys_bin(), "-q", "-l", str(OUT / f"{tag}.log"), "-s", str(OUT / f"{tag}.ys")],
                       capture_output=True, text=True)
    if r.returncode != 0:
        raise SystemExit(f"synth: yosys failed on {tag} (log: {OUT / (tag + '.log')}):\n"
                         f"{r.stderr[-2000:]}{r.stdout[-2000:]}")
    return netlist


def set_defaults(text: str, params: dict, name: str) -> str:
    """A module's source with the defaults of ``params`` replaced (a number, a
    name or a macro call such as `TNI_IST_STAGES(TRI_TEST))."""
    for k, v in params.items():
        text, n = re.subn(rf"(\bparameter\s+{k}\s*=\s*)(?:`\w+\([^)]*\)|[^,\s)]+)", rf"\g<1>{v}",
                          text, count=1)
        if n != 1:
            raise SystemExit(f"synth: {name} has no parameter {k}")
    return text


def synth_one(unit: str, fmt: tuple[int, int], stages: int | None, flatten: bool,
              lib_name: str = libs.DEFAULT, clock_mhz: float = CLOCK_MHZ,
              run_sta: bool = True, params: dict | None = None) -> dict:
    """Map one unit onto ``lib_name`` for ``clock_mhz``; stages None keeps the unit's
    default.  ``params``: more parameters of the top (a whole unit's pipeline depths),
    named in the run's files."""
    lib = libs.get(lib_name)
    lib_path = libs.liberty(lib_name)
    top, extra = UNITS[unit]
    more = dict(params or {})
    extra = {**extra, **more}
    mods = rtl_closure(top)
    files = " ".join(str(p) for p in rtl_sources(*mods))
    whole = unit in WHOLE
    # the format, where the top has one (an L1 has none)
    has_fmt = re.search(r"\bparameter\s+EXP_W\b", rtl_sources(top)[0].read_text())
    params = {**({"EXP_W": fmt[0], "MAN_W": fmt[1]} if has_fmt else {}), **extra}
    if not whole and unit not in CORES:     # whole units are synthesised as simulated
        if stages is None:
            stages = default_stages(unit)
        params["STAGES"] = stages
    chparam = f"chparam {' '.join(f'-set {k} {v}' for k, v in params.items())} {top}"
    if whole:
        # yosys 0.23 trips over its own derived-module cache (an assert in
        # rtlil.cc) when the top of a deep hierarchy is derived with chparam or
        # hierarchy -chparam: give the top its parameters as defaults in a copy
        src = next(p for p in rtl_sources(*mods) if p.stem == top)
        text = set_defaults(src.read_text(), params, src.name)
        OUT.mkdir(parents=True, exist_ok=True)
        named = "".join(f"-{k.lower()}{v}" for k, v in more.items())
        copy = OUT / f"{unit}-{fmt[0]}-{fmt[1]}{named}.{top}.v"
        copy.write_text(text)
        files = " ".join(str(copy if p.stem == top else p) for p in rtl_sources(*mods))
        chparam = ""        # the copy has them
    read = f"read_verilog -I{ROOT / 'rtl' / 'include'} {files}\n{chparam}"
    st_tag = "" if whole or unit in CORES or stages is None else f"-s{stages}"
    st_tag += "".join(f"-{k.lower()}{v}" for k, v in more.items())
    tag = f"{unit}-{fmt[0]}-{fmt[1]}{st_tag}{'-flat' if flatten else ''}{flow_tag()}-{lib_name}-{clock_mhz:g}"
    OUT.mkdir(parents=True, exist_ok=True)
    if whole:
        # synth up to its `fine` step (memory -nomap included), the big modules
        # keeping their hierarchy (KEEP_HIERARCHY); every memory port becomes a
        # macro of its timing view (synth/rfmodel.py) and counts as storage bits.
        # An area-only run (no STA) keeps the whole hierarchy and maps the logic
        # the quick way (yosys's fast ABC, then the library mapping), as every
        # gate count of whole units before 2026-12-16 night: minutes, where the
        # full steps take about 42 minutes for the T&I unit (kept hierarchical)
        keep = "" if flatten else keep_hierarchy_cmd(KEEP_HIERARCHY) + "\n"
        read = f"{read}\nread_verilog -lib {rfmodel.cells_verilog(OUT)}"
        tag += "" if run_sta else "-area"
        quick = f"opt -fast -full\n{techmap_step()}\nopt -fast\nabc -fast\nopt -fast"
        core = f"""{keep}synth {'-flatten' if run_sta or flatten else ''} -top {top} -run begin:fine
tee -q -o {OUT / (tag + '.mem.txt')} dump t:$mem_v2 t:$paramod* t:tni_*
techmap -map {rfmodel.map_verilog(OUT)} t:$mem_v2
{fine_steps(top) if run_sta else quick}"""
    else:
        core = f"""synth {'-flatten' if flatten else ''} -top {top} -run begin:fine
{fine_steps(top)}"""
    t0 = time.time()
    netlist = run_flow(tag, read, top, core, lib_name, clock_mhz)
    ff_txt = (OUT / f"{tag}.ff.txt").read_text()
    st = (OUT / f"{tag}.stat.txt").read_text()
    # with hierarchy, the totals follow "design hierarchy"; flat designs have one section
    ff_txt = ff_txt.split("=== design hierarchy ===")[-1]
    st = st.split("=== design hierarchy ===")[-1]
    ffs = sum(int(n) for n in re.findall(r"\$_\w*DFF\w*\s+(\d+)", ff_txt))
    mem = sum(int(n) for n in re.findall(r"Number of memory bits:\s+(\d+)", ff_txt))
    if whole:
        mem = memory_bits((OUT / f"{tag}.mem.txt").read_text(), top)
    m = re.search(r"Chip area for (?:top )?module '\S+':\s+([\d.]+)", st)
    area = float(m.group(1)) if m else 0.0
    nand2 = libs.cell_area(lib_path, lib.nand2)
    # flip-flop area: every sequential cell of the library the mapped design uses
    ff_area = 0.0
    for cell, n in re.findall(r"^\s+(\S+)\s+(\d+)$", st, re.M):
        if libs.has_cell(lib_path, cell) and libs.is_sequential(lib_path, cell):
            ff_area += int(n) * libs.cell_area(lib_path, cell)
    abc_delay = re.findall(r"Delay =\s+([\d.]+) ps", (OUT / f"{tag}.log").read_text())
    row = {"unit": unit, "format": f"{fmt[0]}/{fmt[1]}",
           "stages": None if whole or unit in CORES else stages, "params": more,
           "flatten": flatten, "adders": ADDERS, "lib": lib_name, "clock_mhz": clock_mhz,
           "area_um2": round(area, 1), "logic_um2": round(area - ff_area, 1),
           "ff_um2": round(ff_area, 1),
           "nand2_eq": round(area / nand2, 1), "logic_nand2": round((area - ff_area) / nand2, 1),
           "flip_flops": ffs, "storage_bits": mem,
           "storage_sram_um2": round(mem * lib.bitcell_um2 * (1 + lib.sram_overhead), 1),
           "storage_as_ff_um2": round(mem * libs.cell_area(lib_path, lib.dff), 1),
           "abc_delay_ns": round(float(abc_delay[-1]) / 1e3, 3) if abc_delay else None,
           "seconds": None}
    extra_libs = ()
    if whole:
        rfmodel.check_shapes((OUT / f"{tag}.mem.txt").read_text())
        shapes = rfmodel.rename_cells(netlist)
        if run_sta:
            rf_lib, rf_rows = rfmodel.liberty(lib_name, clock_mhz, shapes, OUT, name=tag)
            extra_libs = (rf_lib,)
            row["register_files"] = rf_rows
    if run_sta:
        t = sta.paths(lib_name, netlist, top, 1e3 / clock_mhz, clocked=ffs > 0,
                      log=OUT / f"{tag}.sta.log", extra_libs=extra_libs)
        row["timing"] = t
        row["min_period_ns"] = t["min_period_ns"]
        row["fmax_mhz"] = t["fmax_mhz"]
        if whole and not flatten:   # the blocks it keeps: where inside it a path misses
            row["blocks"] = sta.block_slacks(netlist)
    row["netlist"] = str(netlist.relative_to(ROOT) if netlist.is_relative_to(ROOT) else netlist)
    row["seconds"] = round(time.time() - t0, 1)
    return row


# the flow's code a run's result depends on (the reports' scripts are not)
FLOW_FILES = ("synth.py", "sta.py", "rfmodel.py", "libs.py", "lcu_ks.v")


def run_digest(unit: str, fmt: tuple[int, int], stages: int | None, flatten: bool, lib_name: str,
               clock_mhz: float, run_sta: bool, params: dict | None) -> str:
    """What a run's result depends on: its arguments, the flow's choices, the RTL
    the unit reads (its modules and every include), the flow's own code and the
    library file."""
    h = hashlib.sha256(json.dumps([unit, fmt, stages, flatten, lib_name, clock_mhz, run_sta,
                                   params or {}, ABC_SCRIPT, ABC_MARGIN, ADDERS]).encode())
    files = rtl_sources(*rtl_closure(UNITS[unit][0])) + sorted((ROOT / "rtl" / "include").glob("*.vh")) \
        + [ROOT / "synth" / f for f in FLOW_FILES]
    for f in files:
        h.update(f.name.encode())
        h.update(f.read_bytes())
    h.update(libs.get(lib_name).file.encode())
    return h.hexdigest()[:20]


def synth_cached(unit: str, fmt: tuple[int, int], stages: int | None, flatten: bool,
                 lib_name: str = libs.DEFAULT, clock_mhz: float = CLOCK_MHZ, run_sta: bool = True,
                 params: dict | None = None, fresh: bool = False) -> dict:
    """synth_one, or its result kept in OUT/runs from a run with the same inputs
    (run_digest): a sweep that stops resumes, and `make timing` reuses the runs of
    `make precision` and of earlier `make timing` calls.  The row says which."""
    if stages is None and unit not in WHOLE and unit not in CORES:
        stages = default_stages(unit)      # the same run as asking for the default
    path = OUT / "runs" / f"{unit}-{run_digest(unit, fmt, stages, flatten, lib_name, clock_mhz, run_sta, params)}.json"
    if path.exists() and not fresh:
        row = json.loads(path.read_text())
        row["reused"] = True
        return row
    row = synth_one(unit, fmt, stages, flatten, lib_name, clock_mhz, run_sta, params)
    row["measured"] = time.strftime("%Y-%m-%d %H:%M")
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(row, indent=1) + "\n")
    row["reused"] = False
    return row


def add_flow_args(ap: argparse.ArgumentParser) -> None:
    """The flow's own choices, shared by synth.py and timing.py."""
    ap.add_argument("--adders", default=ADDERS, choices=sorted(ADDER_MAPS),
                    help="carry chains: ks Kogge-Stone (synth/lcu_ks.v), bk yosys's Brent-Kung")
    ap.add_argument("--abc-margin", type=float, default=ABC_MARGIN,
                    help=f"ABC maps for this fraction of the clock period (default {ABC_MARGIN})")


def set_flow(a: argparse.Namespace) -> None:
    global ADDERS, ABC_MARGIN
    if not 0.5 <= a.abc_margin <= 1.0:
        raise SystemExit(f"synth: --abc-margin {a.abc_margin:g} is outside 0.5..1.0")
    ADDERS = a.adders
    ABC_MARGIN = a.abc_margin


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--lib", default=libs.DEFAULT, help=f"one of {', '.join(libs.LIBS)}")
    ap.add_argument("--units", default=",".join(DEFAULT_UNITS),
                    help=f"comma list (default: the datapath units; also {', '.join(sorted(WHOLE))})")
    ap.add_argument("--formats", default="8/23,5/10")
    ap.add_argument("--stages", type=int, default=None,
                    help="pipeline stages of the datapath units (default: each unit's own)")
    ap.add_argument("--clock-mhz", type=float, default=CLOCK_MHZ, help="the mapping and timing target")
    ap.add_argument("--no-sta", action="store_true", help="area only, no OpenSTA run")
    ap.add_argument("--out", default=str(OUT / "report.json"), help="report file")
    ap.add_argument("--flatten", action="store_true",
                    help="flatten the whole units entirely (default: timed, everything but "
                         f"{', '.join(KEEP_HIERARCHY)}; area only, nothing; the datapath "
                         "units always are)")
    add_flow_args(ap)
    a = ap.parse_args()
    set_flow(a)
    lib = libs.get(a.lib)
    lib_path = libs.liberty(a.lib)
    rows = []
    units = [u for u in a.units.split(",") if u]
    for u in units:
        if u not in UNITS:
            raise SystemExit(f"synth: unknown unit {u!r} (known: {', '.join(UNITS)})")
    print(f"{a.lib}: {lib.corner}; NAND2-eq = area / {lib.nand2} "
          f"({libs.cell_area(lib_path, lib.nand2)} um2); clock target {a.clock_mhz:g} MHz")
    print(f"{'unit':<16} {'format':>6} {'area um2':>10} {'NAND2-eq':>9} {'logic':>8} {'FFs':>6} "
          f"{'storage':>8} {'SRAM um2':>9} {'path ns':>8} {'Fmax MHz':>9}")
    for fs in a.formats.split(","):
        fmt = tuple(int(v) for v in fs.split("/"))
        for u in units:
            r = synth_one(u, fmt, a.stages, a.flatten or u not in WHOLE, a.lib, a.clock_mhz,
                          not a.no_sta)
            rows.append(r)
            path = f"{r['min_period_ns']:>8.3f} {r['fmax_mhz']:>9.0f}" if r.get("fmax_mhz") else \
                f"{'-':>8} {'-':>9}"
            print(f"{u:<16} {r['format']:>6} {r['area_um2']:>10.0f} {r['nand2_eq']:>9.0f} "
                  f"{r['logic_nand2']:>8.0f} {r['flip_flops']:>6} {r['storage_bits']:>8} "
                  f"{r['storage_sram_um2']:>9.0f} {path}", flush=True)
    out = Path(a.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    rep = {"lib": a.lib, "corner": lib.corner, "liberty": lib.file,
           "nand2_cell": lib.nand2, "nand2_um2": libs.cell_area(lib_path, lib.nand2),
           "clock_mhz": a.clock_mhz, "abc_script": ABC_SCRIPT, "abc_margin": ABC_MARGIN,
           "adders": ADDERS,
           "flatten": a.flatten,
           "sram_model": {"bitcell_um2": lib.bitcell_um2, "overhead": lib.sram_overhead,
                          "source": lib.bitcell_source},
           "sta_assumptions": sta.ASSUMPTIONS,
           "yosys": subprocess.run([yosys_bin(), "-V"], capture_output=True, text=True).stdout.strip(),
           "rows": rows}
    out.write_text(json.dumps(rep, indent=2) + "\n")
    print(f"wrote {out}")


if __name__ == "__main__":
    libs.run(main)
