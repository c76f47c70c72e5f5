# SPDX-License-Identifier: MIT
"""Gate counts with yosys: NAND2-equivalents of logic, flip-flops, storage bits.

    python synth/synth.py [--units a,b] [--formats 8/23,5/10] [--stages N]

For every unit and format: read the RTL, set parameters, `synth`, check there
are no latches, count flip-flops, `dffunmap`, map the logic with abc onto
synth/cells.lib (areas in NAND2 units) and read the area.  Flip-flops are
reported as a count (and as NAND2-eq at FF_NAND2 each, in the total) so that
storage can be told apart.

Whole units (tni_trv_two, tni_trv_single, tni_top_two, tni_top_single) keep their
register arrays -- ray buffer, FIFOs, cache tags and data -- as memories: they
would be register files or SRAM macros, so they are reported as storage bits and
their read and write ports are not in the logic count.  These units are mapped
with their hierarchy (each distinct module once, counted per instance).
Writes sim_build/synth/report.json (--out) and prints a table.
"""
from __future__ import annotations

import argparse
import json
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
from tb.common.sim import rtl_sources  # noqa: E402

LIB = ROOT / "synth" / "cells.lib"
OUT = ROOT / "sim_build" / "synth"
FF_NAND2 = 4.5  # NAND2-eq of one D flip-flop, for the totals

GEOM = ["tni_fpc_add", "tni_fpc_mul", "tni_fpc_round", "tni_fpc_rcp", "tni_fpc_sel", "tni_fpc_le", "tni_fpc_key",
        "tni_fpc_step", "tni_fpc_vec", "tni_pipe", "tni_skid"]

# unit -> (modules to read, extra parameters)
UNITS = {
    "tni_fp_add": (["tni_fp_add", "tni_fpc_add", "tni_fpc_round", "tni_pipe", "tni_skid"], {}),
    "tni_fp_mul": (["tni_fp_mul", "tni_fpc_mul", "tni_fpc_round", "tni_pipe", "tni_skid"], {}),
    "tni_fp_rcp": (["tni_fp_rcp", "tni_fpc_rcp", "tni_pipe", "tni_skid"], {}),
    "tni_fp_minmax": (["tni_fp_minmax", "tni_fpc_cmp", "tni_fpc_key", "tni_pipe", "tni_skid"], {}),
    "tni_ray_aabb2": (["tni_ray_aabb2", "tni_ray_box_c", *GEOM], {}),
    "tni_ray_aabb1": (["tni_ray_aabb1", "tni_ray_box_c", *GEOM], {}),
    "tni_ist_dp_mt": (["tni_ist_dp", "tni_tri_mt_c", "tni_tri_wt_c", *GEOM], {"TRI_TEST": 0}),
    "tni_ist_dp_wt": (["tni_ist_dp", "tni_tri_mt_c", "tni_tri_wt_c", *GEOM], {"TRI_TEST": 1}),
}
# whole units: the register arrays (ray buffer, FIFOs, cache tags and data) stay
# memories, reported as storage bits; the rest is mapped as logic
ALL_RTL = ["tni_top", "tni_trv", "tni_step_two", "tni_step_single", "tni_stack_next", "tni_ist", "tni_l1",
           "tni_mem_arb", "tni_fifo", "tni_arb", "tni_ray_aabb1", "tni_ray_aabb2",
           "tni_ray_valid_c", "tni_ist_dp", "tni_tri_mt_c", "tni_tri_wt_c", "tni_ray_box_c", *GEOM]
TRV_RTL = ["tni_trv", "tni_step_two", "tni_step_single", "tni_stack_next", "tni_fifo", "tni_ray_aabb1",
           "tni_ray_aabb2", "tni_ray_valid_c", "tni_ray_box_c", *GEOM]
UNITS.update({
    "tni_trv_two": (TRV_RTL, {"ARCH": 0, "SLOTS": 128}),   # as in tni_top's default configuration
    "tni_trv_single": (TRV_RTL, {"ARCH": 1, "SLOTS": 128}),
    "tni_top_two": (ALL_RTL, {"ARCH": 0}),
    "tni_top_single": (ALL_RTL, {"ARCH": 1}),
})
WHOLE = {"tni_trv_two", "tni_trv_single", "tni_top_two", "tni_top_single"}
TOPS = {"tni_ist_dp_mt": "tni_ist_dp", "tni_ist_dp_wt": "tni_ist_dp", "tni_top_two": "tni_top",
        "tni_top_single": "tni_top", "tni_trv_two": "tni_trv", "tni_trv_single": "tni_trv"}
DEFAULT_UNITS = [u for u in UNITS if u not in WHOLE]


def yosys_bin():
    y = shutil.which("yosys")
    if not y:
        raise SystemExit("synth: yosys not found (make synth installs Debian's yosys)")
    return y


def memory_bits(dump: str, top: str) -> int:
    """Storage bits of a hierarchy from `dump` of its $mem_v2 and instance cells:
    WIDTH x SIZE of every memory, times the instances of the module holding it."""
    mods: dict[str, dict] = {}
    cur = cell = None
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


def synth_one(unit: str, fmt: tuple[int, int], stages: int, flatten: bool) -> dict:
    mods, extra = UNITS[unit]
    top = TOPS.get(unit, unit)
    files = " ".join(str(p) for p in rtl_sources(*mods))
    whole = unit in WHOLE
    params = {"EXP_W": fmt[0], "MAN_W": fmt[1], **extra}
    if not whole:           # whole units are synthesised as simulated (their defaults)
        params["STAGES"] = stages
    chparam = f"chparam {' '.join(f'-set {k} {v}' for k, v in params.items())} {top}"
    if whole:
        # yosys 0.23 trips over its own derived-module cache (an assert in
        # rtlil.cc) when the top of a deep hierarchy is derived with chparam or
        # hierarchy -chparam: give the top its parameters as defaults in a copy
        src = next(p for p in rtl_sources(*mods) if p.stem == top)
        text = src.read_text()
        for k, v in params.items():
            text, n = re.subn(rf"(\bparameter\s+{k}\s*=\s*)[^,\s)]+", rf"\g<1>{v}", text, count=1)
            if n != 1:
                raise SystemExit(f"synth: {src.name} has no parameter {k}")
        OUT.mkdir(parents=True, exist_ok=True)
        copy = OUT / f"{unit}-{fmt[0]}-{fmt[1]}.{top}.v"
        copy.write_text(text)
        files = " ".join(str(copy if p.stem == top else p) for p in rtl_sources(*mods))
        chparam = ""        # the copy has them
    tag = f"{unit}-{fmt[0]}-{fmt[1]}{'' if whole else f'-s{stages}'}{'-flat' if flatten else ''}"
    OUT.mkdir(parents=True, exist_ok=True)
    if whole:
        # synth up to its `fine` step (memory -nomap included), then map without
        # memory_map: memories stay $mem cells and count as storage bits
        core = f"""synth {'-flatten' if flatten else ''} -top {top} -run begin:fine
tee -q -o {OUT / (tag + '.mem.txt')} dump t:$mem_v2 t:$paramod* t:tni_*
opt -fast -full
techmap
opt -fast
abc -fast
opt -fast"""
    else:
        core = f"synth {'-flatten' if flatten else ''} -top {top}"
    script = f"""
read_verilog -I{ROOT / 'rtl' / 'include'} {files}
{chparam}
hierarchy -check -top {top}
{core}
select -assert-none t:$dlatch t:$_DLATCH_*
tee -o {OUT / (tag + '.ff.txt')} stat -top {top}
dffunmap
abc -liberty {LIB}
opt_clean
tee -o {OUT / (tag + '.stat.txt')} stat -liberty {LIB} -top {top}
"""
    (OUT / f"{tag}.ys").write_text(script)
    t0 = time.time()
    r = subprocess.run([yosys_bin(), "-q", "-s", str(OUT / f"{tag}.ys")], capture_output=True,
                       text=True)
    if r.returncode != 0:
        raise SystemExit(f"synth: yosys failed on {tag}:\n{r.stderr[-2000:]}{r.stdout[-2000:]}")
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
    logic = float(m.group(1)) if m else 0.0
    return {"unit": unit, "format": f"{fmt[0]}/{fmt[1]}", "stages": None if whole else stages,
            "flatten": flatten, "logic_nand2": round(logic, 1), "flip_flops": ffs, "storage_bits": mem,
            "total_nand2": round(logic + FF_NAND2 * ffs, 1), "seconds": round(time.time() - t0, 1)}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--units", default=",".join(DEFAULT_UNITS),
                    help=f"comma list (default: the datapath units; also {', '.join(sorted(WHOLE))})")
    ap.add_argument("--formats", default="8/23,5/10")
    ap.add_argument("--stages", type=int, default=1)
    ap.add_argument("--out", default=str(OUT / "report.json"), help="report file")
    ap.add_argument("--flatten", action="store_true",
                    help="flatten before mapping (slower; optimises across module boundaries)")
    a = ap.parse_args()
    rows = []
    units = [u for u in a.units.split(",") if u]
    for u in units:
        if u not in UNITS:
            raise SystemExit(f"synth: unknown unit {u!r} (known: {', '.join(UNITS)})")
    print(f"{'unit':<16} {'format':>6} {'logic NAND2':>12} {'FFs':>6} {'storage':>8} {'total NAND2':>12}")
    for fs in a.formats.split(","):
        fmt = tuple(int(v) for v in fs.split("/"))
        for u in units:
            r = synth_one(u, fmt, a.stages, a.flatten)
            rows.append(r)
            print(f"{u:<16} {r['format']:>6} {r['logic_nand2']:>12.0f} {r['flip_flops']:>6} "
                  f"{r['storage_bits']:>8} {r['total_nand2']:>12.0f}", flush=True)
    out = Path(a.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    rep = {"cell_library": str(LIB.relative_to(ROOT)), "ff_nand2": FF_NAND2, "flatten": a.flatten,
           "yosys": subprocess.run([yosys_bin(), "-V"], capture_output=True, text=True).stdout.strip(),
           "rows": rows}
    out.write_text(json.dumps(rep, indent=2) + "\n")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
