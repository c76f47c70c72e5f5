# SPDX-License-Identifier: MIT
"""The paper's Table 2 measured (issue 15): the T&I system of N cores (tni_sys:
N T&I units of 4 TRVs and 1 IST, 500 MHz, sharing an L2 in front of one memory
port) at 1280x720, every hit checked against the golden model.

For each scene and ray kind and each core count: total and per-core MRPS, the
scaling over one core, the L2's hit rate, the DRAM bandwidth used against the
memory's peak, the row-buffer hit rate, and the bound that limits the point
(the cores' TRV and IST bounds, the memory's peak); the unit alone (no L2) on the
same memory as a reference row.  Prints a line per run and a table; writes
sim_build/bench/table2.json, table2.md and table2.png (MRPS against cores and
against the DRAM bandwidth used).  Then (unless --no-area) the area: the
four-core system (synth/synth.py unit tni_sys_4) and one T&I unit mapped onto
the library the area-only way, storage bits as an SRAM estimate with the L2's
shown apart, carried to the paper's 28 nm by the square of the node ratio, and
the four-core MRPS per mm2 beside the paper's Table 2.

    python bench/table2.py [--scenes forest,shared:sponza] [--kinds primary,shadow]
                           [--cores 1,2,4,8] [--res 1280x720] [--dram lpddr3|fixed]
                           [--l2-banks 2] [--l2-sets 512] [--l2-ways 8] [--core-block 256] [--fronts N]
                           [--no-area] [--lib nangate45]

Scenes: names in scenes/, or shared:NAME for a mesh of ../shared/scenes (one light).
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from model.cli import UsageError, parse_res  # noqa: E402
from model.scene import SHARED_SCENES, SceneError, shared_scene_text  # noqa: E402
from tb.tni import dram  # noqa: E402
from tb.tni.flags import add_build_args, build_kwargs  # noqa: E402
from tb.tni.host import CORE_BLOCK, FRONTS, RtlConfig  # noqa: E402
from tb.tni.sweep import CLOCK_MHZ, frame, synth_flow  # noqa: E402

OUT = ROOT / "sim_build" / "bench"
# the paper's Table 2: four T&I units at 500 MHz in 28 nm, 6.82 mm2 of T&I area
PAPER = {"node_nm": 28, "ti_mm2": 6.82, "cores": 4, "mrps": {"forest": 217.6, "conference": 297.6}}
SYS_UNIT, CORE_UNIT = "tni_sys_4", "tni_top_two"     # synth/synth.py UNITS


def scene_path(name: str, res) -> str:
    """A scene of scenes/ by name, or a shared mesh's scene file written here."""
    if not name.startswith("shared:"):
        if not (ROOT / "scenes" / f"{name}.toml").is_file():
            raise SystemExit(f"table2: scene {name!r}: not a scene of {ROOT / 'scenes'}")
        return name
    mesh = name[len("shared:"):]
    if not SHARED_SCENES.is_dir():
        raise SystemExit(f"table2: scene {name!r}: the shared scenes folder {SHARED_SCENES} is absent")
    try:
        text = shared_scene_text(mesh, *res, 1)
    except SceneError as e:
        raise SystemExit(f"table2: scene {name!r}: {e}")
    path = OUT / "table2-scenes" / f"{mesh}.toml"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return str(path)


def row_of(scene: str, kind: str, cores: int, s: dict) -> dict:
    return {"scene": scene, "kind": kind, "cores": cores, "rays": s["rays"], "cycles": s["cycles"],
            "mrps": s["mrps"], "mrps_per_core": s["mrps"] / max(1, cores),
            "scaling": None,       # set once the scene's 1-core row is in (scale)
            "l2_hit_rate": s["l2_hit_rate"], "dram_bytes_per_ray": s["dram_bytes_per_ray"],
            "dram_gb_per_s": s["dram_bytes_per_cycle"] * CLOCK_MHZ / 1000,
            "dram_peak_gb_per_s": s["dram_peak_bytes_per_cycle"] * CLOCK_MHZ / 1000,
            "dram_row_hit_rate": s["dram_row_hit_rate"], "bounds": s["bounds"],
            "tightest_bound": s["tightest_bound"], "utilisation": s["utilisation"],
            "mismatches": s["mismatches"], "sim_wall_s": s["sim_wall_s"], "rtl_run_s": s["rtl_run_s"]}


def scale(rows: list[dict]):
    """Each row's MRPS over its scene and kind's 1-core system's (where that ran)."""
    one = {(r["scene"], r["kind"]): r["mrps"] for r in rows if r["cores"] == 1}
    for r in rows:
        base = one.get((r["scene"], r["kind"]))
        r["scaling"] = r["mrps"] / base if base and r["cores"] else None


def line(r: dict) -> str:
    def pct(v):
        return "-" if v is None else f"{100 * v:.1f}%"
    scaling = "-" if r["scaling"] is None else f"{r['scaling']:.2f}x"
    return (f"| {r['scene']} | {r['kind']} | {r['cores'] or 'unit alone'} | {r['mrps']:.2f} | "
            f"{r['mrps_per_core']:.2f} | {scaling} | {pct(r['l2_hit_rate'])} | "
            f"{r['dram_gb_per_s']:.2f} of {r['dram_peak_gb_per_s']:g} | {pct(r['dram_row_hit_rate'])} | "
            f"{r['tightest_bound']} {pct(r['utilisation'])} | {r['mismatches']} |")


def area(lib: str) -> dict:
    """The four-core system and one T&I unit on `lib`, mapped the area-only way
    (synth.synth_cached keeps each mapping while its inputs are unchanged):
    logic, flip-flops, storage bits and their SRAM estimate, the L2's bits, mm2
    at the library's node and carried to the paper's by (PAPER node / node)^2."""
    synth = synth_flow()
    import libs                 # beside synth.py
    L = libs.get(lib)
    shrink = (PAPER["node_nm"] / L.node_nm) ** 2      # the area at the paper's node over the library's
    rows = {}
    for u in (CORE_UNIT, SYS_UNIT):
        print(f"  mapping {u} on {lib} (area only; minutes) ...", file=sys.stderr, flush=True)
        r = synth.synth_cached(u, (8, 23), None, False, lib, synth.CLOCK_MHZ, False)
        dump = (synth.OUT / (Path(r["netlist"]).name.removesuffix(".netlist.v") + ".mem.txt")).read_text()
        mods = {ln.split(None, 1)[1].lstrip("\\") for ln in dump.splitlines() if ln.startswith("module ")}
        l2_bits = sum(synth.memory_bits(dump, m) for m in mods if synth.module_base(m) == "tni_l2")
        mm2 = (r["logic_um2"] + r["ff_um2"] + r["storage_sram_um2"]) / 1e6     # synth's SRAM estimate
        rows[u] = {"unit": u, "logic_um2": r["logic_um2"], "ff_um2": r["ff_um2"], "flip_flops": r["flip_flops"],
                   "nand2_eq": r["nand2_eq"], "storage_bits": r["storage_bits"], "l2_bits": l2_bits,
                   "storage_sram_um2": r["storage_sram_um2"],
                   "l2_sram_um2": round(r["storage_sram_um2"] * l2_bits / max(1, r["storage_bits"]), 1),
                   "mm2": round(mm2, 3), "mm2_at_paper_node": round(mm2 * shrink, 3), "measured": r.get("measured")}
    return {"lib": lib, "corner": L.corner, "node_nm": L.node_nm, "paper_node_nm": PAPER["node_nm"],
            "shrink": shrink, "scaling": f"area x ({PAPER['node_nm']}/{L.node_nm})^2 = x{shrink:.3f}",
            "sram_model": f"{L.bitcell_um2} um2 a bit x {1 + L.sram_overhead:g} ({L.bitcell_source})",
            "flow": "yosys area-only mapping (hierarchy kept, abc -fast), no timing", "rows": rows}


def area_lines(ar: dict, rows: list[dict]) -> list[str]:
    """The area table, and MRPS per mm2 of the four-core rows beside the paper's."""
    u, s = ar["rows"][CORE_UNIT], ar["rows"][SYS_UNIT]
    n = ar["paper_node_nm"]
    out = [f"Area on {ar['lib']} ({ar['corner']}; {ar['flow']}); storage as SRAM, {ar['sram_model']}; "
           f"carried to {n} nm by {ar['scaling']}.", "",
           f"| block | logic + FF mm2 | storage bits | of them L2 | storage (SRAM) mm2 | total mm2 | at {n} nm |",
           "|---|---|---|---|---|---|---|"]
    for name, r in (("one T&I unit", u), ("4-core system", s)):
        out.append(f"| {name} | {(r['logic_um2'] + r['ff_um2']) / 1e6:.3f} | {r['storage_bits']:,} | "
                   f"{r['l2_bits']:,} | {r['storage_sram_um2'] / 1e6:.3f} | {r['mm2']:.3f} | "
                   f"{r['mm2_at_paper_node']:.3f} |")
    no_l2 = s["mm2_at_paper_node"] - s["l2_sram_um2"] / 1e6 * ar["shrink"]
    out.append(f"| paper, four T&I units | | | | | | {PAPER['ti_mm2']} |")
    out += ["", f"| scene | rays | MRPS (4 cores) | MRPS/mm2 at {n} nm | without the L2's SRAM | paper |",
            "|---|---|---|---|---|---|"]
    for r in rows:
        if r["cores"] == PAPER["cores"]:
            p = PAPER["mrps"].get(r["scene"])
            paper = f"{p / PAPER['ti_mm2']:.1f} ({p} / {PAPER['ti_mm2']})" if p and r["kind"] == "primary" else "-"
            out.append(f"| {r['scene']} | {r['kind']} | {r['mrps']:.2f} | "
                       f"{r['mrps'] / s['mm2_at_paper_node']:.1f} | {r['mrps'] / no_l2:.1f} | {paper} |")
    return out


def plot(rows: list[dict], path: Path, panel=(480, 340)):
    """table2.png: MRPS against cores, and against the DRAM bandwidth used (the
    peak a dashed line), a line per scene and ray kind, each point its cores."""
    from PIL import Image, ImageDraw
    series = {}
    for r in rows:
        if r["cores"]:
            series.setdefault(f"{r['scene']} {r['kind']}", []).append(r)
    im = Image.new("RGB", (2 * panel[0], panel[1] + 24), "white")
    d = ImageDraw.Draw(im)
    d.text((8, 6), f"The T&I system at {CLOCK_MHZ:g} MHz: MRPS against cores (left) and DRAM GB/s used (right)",
           fill="black")
    colours = [(50, 110, 190), (200, 90, 40), (60, 150, 80), (150, 80, 160)]
    peak = rows[0]["dram_peak_gb_per_s"] if rows else 1.0
    ymax = max((r["mrps"] for r in rows), default=1.0) * 1.1
    for k, (xkey, xmax, xlabel) in enumerate((("cores", max((r["cores"] for r in rows), default=1) + 1, "cores"),
                                               ("dram_gb_per_s", peak * 1.05, "DRAM GB/s used"))):
        x0, y0, (pw, ph) = k * panel[0], 24, panel
        L, R, T, B = x0 + 50, x0 + pw - 20, y0 + 10, y0 + ph - 40

        def xy(r):
            return L + (R - L) * r[xkey] / xmax, B - (B - T) * r["mrps"] / ymax
        d.rectangle((L, T, R, B), outline="black")
        d.text((L, B + 6), "0", fill="black")
        d.text((R - 30, B + 6), f"{xmax:.3g}", fill="black")
        d.text((L + (R - L) // 2 - 40, B + 20), xlabel, fill="black")
        d.text((x0 + 4, T), f"{ymax:.0f}", fill="black")
        d.text((x0 + 4, B - 10), "0", fill="black")
        if xkey == "dram_gb_per_s":
            xp = L + (R - L) * peak / xmax
            for y in range(int(T), int(B), 8):
                d.line((xp, y, xp, y + 4), fill=(130, 130, 130))
            d.text((xp - 60, T + 4), f"peak {peak:g}", fill=(130, 130, 130))
        for n, (name, pts) in enumerate(series.items()):
            c = colours[n % len(colours)]
            pts = sorted(pts, key=lambda r: r["cores"])
            d.line([xy(r) for r in pts], fill=c, width=2)
            for r in pts:
                x, y = xy(r)
                d.ellipse((x - 3, y - 3, x + 3, y + 3), fill=c)
                d.text((x + 5, y - 12), f"{r['cores']}: {r['mrps']:.0f}", fill=c)
            d.text((L + 8, T + 6 + 12 * n), name, fill=c)
    im.save(path)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="bench/table2.py")
    ap.add_argument("--scenes", default="forest")
    ap.add_argument("--kinds", default="primary", help="primary and/or shadow")
    ap.add_argument("--cores", default="1,2,4", help="core counts (comma list)")
    ap.add_argument("--res", default="1280x720")
    ap.add_argument("--dram", default="lpddr3", choices=list(dram.MODELS))
    add_build_args(ap, only=("--l2-banks", "--l2-sets", "--l2-ways"))
    ap.add_argument("--core-block", type=int, default=CORE_BLOCK, help="rays a core takes at a time")
    ap.add_argument("--fronts", type=int, default=FRONTS, help="the screen walk's fronts (policy.tile_order)")
    ap.add_argument("--no-unit", action="store_true", help="leave out the unit-alone reference row")
    ap.add_argument("--no-area", action="store_true", help="leave out the area and MRPS per mm2")
    ap.add_argument("--lib", default="nangate45", help="the library of the area (synth/libs.py)")
    ap.add_argument("--out", default=str(OUT / "table2.json"))
    a = ap.parse_args(argv)
    try:
        res = parse_res(a.res)
        cores = [int(c) for c in a.cores.split(",")]
    except (UsageError, ValueError) as e:
        raise SystemExit(f"table2: --res/--cores: {e}")
    kinds = a.kinds.split(",")
    if not kinds or not set(kinds) <= {"primary", "shadow"}:
        raise SystemExit(f"table2: --kinds {a.kinds!r}: expected primary and/or shadow")
    counts = ([] if a.no_unit else [0]) + cores
    cfgs = {}
    for c in counts:
        cfg = RtlConfig(cores=c, dram=a.dram, core_block=a.core_block, fronts=a.fronts, **build_kwargs(a))
        try:
            cfg.check()
        except ValueError as e:
            raise SystemExit(f"table2: {e}")
        cfgs[c] = cfg
    scenes = {s: scene_path(s, res) for s in a.scenes.split(",")}
    t0 = time.time()
    rows = []
    mem = dram.describe(dram.preset(a.dram), cfgs[counts[0]])
    block = a.core_block
    print(f"table2: {len(scenes) * len(kinds) * len(counts)} runs at {a.res}, DRAM {mem}, "
          f"L2 {a.l2_banks} banks x {a.l2_sets} sets x {a.l2_ways} ways x 64 B, {block}-ray blocks a core, "
          f"the screen walked on {a.fronts} front{'s' if a.fronts > 1 else ''}",
          flush=True)
    for s, path in scenes.items():
        for k in kinds:
            for c in counts:
                print(f"  {s} {k}: {c or 'the unit alone'}{' cores' if c else ''} ...", file=sys.stderr, flush=True)
                try:
                    f = frame(path, res, cfgs[c], trace=False, kind=k, label=f"{k}-c{c}")
                except ValueError as e:       # a scene without lights has no shadow rays
                    raise SystemExit(f"table2: {s}: {e}")
                rows.append(row_of(s, k, c, f))
                scale(rows)
                print(line(rows[-1]), flush=True)
    head = ["| scene | rays | cores | MRPS | per core | over 1 core | L2 hits | DRAM GB/s used of peak | "
            "DRAM row hits | bound, use | mismatches |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    md = [f"# Table 2 measured: the T&I system at {a.res} (500 MHz)", "",
          f"Memory: {mem}. Shared L2: {a.l2_banks} banks x {a.l2_sets} sets x {a.l2_ways} ways x 64 B "
          f"({a.l2_banks * a.l2_sets * a.l2_ways * 64 // 1024} KiB). Each core: 4 TRVs, 1 IST, the bench's "
          f"default L1s; the primary rays' Morton walk on {a.fronts} front(s) (tb/tni/policy.py tile_order); "
          f"each core takes the next {block} rays of the send order when it has sent its last. "
          "Every hit checked against the golden model.", "", *head, *map(line, rows), ""]
    ar = None if a.no_area else area(a.lib)
    if ar:
        md += [*area_lines(ar, rows), ""]
    out = Path(a.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps({"res": a.res, "dram": mem, "rows": rows, "area": ar,
                               "seconds": round(time.time() - t0)}, indent=2, default=float) + "\n")
    out.with_suffix(".md").write_text("\n".join(md) + "\n")
    plot(rows, out.with_suffix(".png"))
    print("\n".join(head))
    print("\n".join(map(line, rows)))
    if ar:
        print("\n".join(area_lines(ar, rows)))
    print(f"wrote {out}, {out.with_suffix('.md')}, {out.with_suffix('.png')} ({time.time() - t0:.0f} s)")
    return 1 if any(r["mismatches"] for r in rows) else 0


if __name__ == "__main__":
    sys.exit(main())
