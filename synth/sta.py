# SPDX-License-Identifier: MIT
"""Static timing with OpenSTA (Debian `opensta`, binary `sta`) on a mapped netlist.

What every figure assumes (the same for every unit and library):
  * one ideal clock on the port `clk` (no skew, no uncertainty), or a virtual
    clock for a purely combinational netlist;
  * inputs arrive 0 ns after the edge, driven by the library's BUF X1; outputs
    are due at the next edge (0 ns output delay) into a load of 4 INV X1 inputs:
    a unit's neighbour registers its side with no logic of its own;
  * the library's own default wire-load model, set explicitly (Nangate45
    5K_hvratio_1_1, SKY130 HD Small); no placement, no parasitics.

Paths are reported in four groups -- register to register, input to register,
register to output, input to output -- each with its start and end points, and
a fifth, the worst path to any check (a register file's write pins included);
the minimum period of the netlist is the worst over them (arrival plus the
capturing cell's setup).
"""
from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import libs

GROUPS = {
    "reg_to_reg": ("[all_registers -clock_pins]", "[all_registers -data_pins]"),
    "in_to_reg": ("$ins", "[all_registers -data_pins]"),
    "reg_to_out": ("[all_registers -clock_pins]", "[all_outputs]"),
    "in_to_out": ("$ins", "[all_outputs]"),
    # the worst path to any timing check: also the register-file macros' write
    # pins (address, data, enable: synth/rfmodel.py), which are not data pins of
    # registers and so end no path of the groups above
    "any": (None, None),
}


# the assumptions of the docstring above, as one line for the reports
ASSUMPTIONS = " ".join(__doc__.split("library):")[1].split("Paths are")[0]
                       .strip(" :\n").split())


def worst_group(t: dict) -> tuple[str, dict]:
    """(group, path) of the least slack in a paths() result."""
    return min(((g, t[g]) for g in GROUPS if t.get(g)), key=lambda x: x[1]["slack_ns"])


def sta_bin() -> str:
    s = shutil.which("sta")
    if not s:
        raise SystemExit("timing: OpenSTA (`sta`) not found (make setup installs Debian's opensta)")
    return s


def _script(lib: libs.Lib, lib_path: Path, netlist: Path, top: str, period_ns: float,
            clocked: bool, groups: dict, extra_libs: tuple) -> str:
    load = 4 * libs.pin_capacitance(lib_path, lib.inv, "A")
    clock = (f"create_clock -name clk -period {period_ns} [get_ports clk]\n"
             "set ins [delete_from_list [all_inputs] [get_ports clk]]" if clocked else
             f"create_clock -name clk -period {period_ns}\nset ins [all_inputs]")
    checks = "\n".join(
        f'puts "@@ {g}"\nreport_checks -path_delay max ' + (f'-from {a} -to {b} ' if a else '')
        + '-digits 4 -fields {input_pins} -format full'
        for g, (a, b) in groups.items() if clocked or g in ("in_to_out", "any"))
    extra = "".join(f"read_liberty {p}\n" for p in extra_libs)
    return f"""read_liberty {lib_path}
{extra}read_verilog {netlist}
link_design {top}
set_wire_load_model -name {lib.wire_load}
{clock}
set_input_delay 0 -clock clk $ins
set_output_delay 0 -clock clk [all_outputs]
set_driving_cell -lib_cell {lib.buf} $ins
set_load {load:.6f} [all_outputs]
{checks}
exit
"""


def _parse_group(text: str) -> dict | None:
    if "No paths found" in text or "Startpoint" not in text:
        return None
    start = re.search(r"Startpoint:\s*(\S+)", text).group(1)
    end = re.search(r"Endpoint:\s*(\S+)", text).group(1)
    arrival = float(re.search(r"([-\d.]+)\s+data arrival time", text).group(1))
    required = float(re.search(r"([-\d.]+)\s+data required time", text).group(1))
    slack = float(re.search(r"([-\d.]+)\s+slack", text).group(1))
    # cells on the path: instance (cell) lines of the full report
    cells = re.findall(r"^\s*[-\d.]+\s+[-\d.]+\s+[\^v]\s+\S+/\S+\s+\((\S+)\)", text, re.M)
    return {"start": start, "end": end, "arrival_ns": arrival, "required_ns": required,
            "slack_ns": slack, "cells_on_path": len(cells) // 2 if cells else None}


def paths(lib_name: str, netlist: Path, top: str, period_ns: float, clocked: bool,
          log: Path | None = None, groups: dict | None = None, extra_libs: tuple = ()) -> dict:
    """The worst path of each group (default GROUPS: name -> (from, to) in OpenSTA's
    terms) at the clock ``period_ns`` (ns); ``extra_libs`` are liberty files read
    beside the library's (the register-array macros of synth/rfmodel.py)."""
    lib = libs.get(lib_name)
    script = _script(lib, libs.liberty(lib_name), netlist, top, period_ns, clocked,
                     groups or GROUPS, tuple(extra_libs))
    tcl = netlist.with_suffix(".sta.tcl")
    tcl.write_text(script)
    r = subprocess.run([sta_bin(), "-no_splash", "-exit", str(tcl)], capture_output=True,
                       text=True, timeout=3600)
    out = r.stdout + r.stderr
    if log is not None:
        log.write_text(out)
    if r.returncode != 0 or "Error" in out:
        err = next((ln for ln in out.splitlines() if "Error" in ln), out[-300:])
        raise SystemExit(f"timing: OpenSTA failed on {netlist.name}: {err.strip()}")
    res = {}
    for chunk in out.split("@@ ")[1:]:
        name, _, body = chunk.partition("\n")
        res[name.strip()] = _parse_group(body)
    worst = [g for g in res.values() if g]
    # the period at which the worst path has zero slack
    res["min_period_ns"] = round(max(period_ns - g["slack_ns"] for g in worst), 4) if worst else 0.0
    res["fmax_mhz"] = round(1e3 / res["min_period_ns"], 1) if res["min_period_ns"] > 0 else None
    res["worst_slack_ns"] = round(min(g["slack_ns"] for g in worst), 4) if worst else None
    res["period_ns"] = period_ns
    return res


def block_slacks(netlist: Path, top_level: int = 1) -> list[dict]:
    """The worst slack per block of a hierarchical netlist that paths() timed: every
    endpoint's worst path (OpenSTA's end format, the same constraints, read from
    the script paths() wrote), grouped by the endpoint's instance path, its first
    ``top_level`` levels; endpoints of the top's own logic form the group "(top)".
    Sorted worst first: where a unit inside the whole one misses the clock."""
    tcl = netlist.with_suffix(".sta.tcl")
    head = tcl.read_text().split('puts "@@')[0]
    ends = netlist.with_suffix(".ends.tcl")
    ends.write_text(head + "report_checks -path_delay max -group_count 1000000 -endpoint_count 1 "
                    "-format end -digits 4\nexit\n")
    r = subprocess.run([sta_bin(), "-no_splash", "-exit", str(ends)], capture_output=True, text=True,
                       timeout=3600)
    worst: dict[str, dict] = {}
    for ln in r.stdout.splitlines():
        m = re.match(r"^(\S+) \(\S+\)\s+[-\d.]+\s+[-\d.]+\s+([-\d.]+)", ln)
        if not m:
            continue
        ep, slack = m.group(1).replace("\\", ""), float(m.group(2))
        # a pin of a cell is <instance path>/<cell>/<pin>; a cell of the top's own
        # logic (flattened: dots in its name) or a port has no instance path
        parts = ep.split("/")
        blk = "/".join(parts[:-2][:top_level]) if len(parts) > 2 else "(top)"
        b = worst.setdefault(blk, {"block": blk, "worst_slack_ns": slack, "endpoint": ep, "endpoints": 0})
        b["endpoints"] += 1
        if slack < b["worst_slack_ns"]:
            b["worst_slack_ns"], b["endpoint"] = slack, ep
    return sorted(worst.values(), key=lambda b: b["worst_slack_ns"])


def fo4_ns(lib_name: str, work: Path) -> float:
    """The library's FO4 delay: the delay per stage of a chain of its X1 inverters,
    each driving four of them, from two chains (8 and 16 stages) so that the
    chain's ends cancel; rise and fall alternate along the chain.  Pin loads
    only (no wire load): the textbook FO4, to carry a path to another process."""
    lib = libs.get(lib_name)
    lib_path = libs.liberty(lib_name)
    a, y = libs.one_in_one_out(lib_path, lib.inv)
    lines = ["module fo4_chain (input in8, input in16, output out8, output out16);"]
    for n in (8, 16):
        lines.append(f"  wire [{n}:0] c{n};")
        lines.append(f"  assign c{n}[0] = in{n};")
        for k in range(n):
            lines.append(f"  {lib.inv} s{n}_{k} (.{a}(c{n}[{k}]), .{y}(c{n}[{k + 1}]));")
            for j in range(3):      # the other three loads of the stage
                lines.append(f"  {lib.inv} l{n}_{k}_{j} (.{a}(c{n}[{k + 1}]), .{y}());")
        lines.append(f"  assign out{n} = c{n}[{n}];")
    lines.append("endmodule")
    work.mkdir(parents=True, exist_ok=True)
    net = work / f"fo4-{lib_name}.v"
    net.write_text("\n".join(lines) + "\n")
    tcl = work / f"fo4-{lib_name}.sta.tcl"
    tcl.write_text(f"""read_liberty {lib_path}
read_verilog {net}
link_design fo4_chain
set_load 0 [get_nets *]
create_clock -name clk -period 10
set_input_delay 0 -clock clk [all_inputs]
set_output_delay 0 -clock clk [all_outputs]
set_driving_cell -lib_cell {lib.inv} [all_inputs]
set_load {4 * libs.pin_capacitance(lib_path, lib.inv, a):.6f} [all_outputs]
puts "@@ 8"
report_checks -from [get_ports in8] -to [get_ports out8] -digits 5
puts "@@ 16"
report_checks -from [get_ports in16] -to [get_ports out16] -digits 5
exit
""")
    r = subprocess.run([sta_bin(), "-no_splash", "-exit", str(tcl)], capture_output=True, text=True,
                       timeout=600)
    out = r.stdout + r.stderr
    arr = {}
    for chunk in out.split("@@ ")[1:]:
        name, _, body = chunk.partition("\n")
        m = re.search(r"([-\d.]+)\s+data arrival time", body)
        if m:
            arr[int(name)] = float(m.group(1))
    if set(arr) != {8, 16}:
        raise SystemExit(f"timing: the FO4 chain did not time on {lib_name}: {out[-300:]}")
    return round((arr[16] - arr[8]) / 8, 5)

