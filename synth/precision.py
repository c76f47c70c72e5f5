# SPDX-License-Identifier: MIT
"""What precision costs in time, first cut: for every FP format, the stage count
each pipelined unit needs to meet the clock, with its area, critical path and
latency; and the T&I unit built at those depths.

    python synth/precision.py [--lib nangate45|sky130hd] [--formats 8/23,8/15,5/10]
                              [--units tni_ray_aabb2,tni_ist_dp_mt,tni_ist_dp_wt]
                              [--clock-mhz 500] [--no-top] [--time-top]
                              [--top-depths 8/23=6/25,...]

Each probe maps the unit at one stage count (synth/synth.py, flattened, as make
timing does) and times it with OpenSTA; the unit meets the clock when its worst
slack is >= 0.  The search starts from a guess (the RTL default for 8/23; for
the IST, the default scaled by the datapath's segment count, which follows the
reciprocal's quotient bits, MAN_W + 1), finds a depth that meets, steps down
by 1, 2, 4, ... stages to one that fails and bisects between them.  It assumes
that a deeper pipeline never times worse; ABC's mapping moves a path by some
40 ps from one depth to the next (README), so every probe is reported, and the
least depth found is the least one measured to meet with its next shallower
one measured to fail.

The T&I unit (tni_top, two-AABB) is then mapped at each format with the box
and IST depths found (area only: yosys's quick hierarchical mapping, the gate
rows' flow; --time-top runs the full, timed flow instead, about 42 minutes per
format for the 8/23 unit here; --no-top skips it).  --top-depths FMT=BOX/IST
gives the T&I unit's BOX_STAGES and IST_STAGES at a format instead of the
search's (with --units '' the T&I unit alone, at depths found by earlier runs);
FMT=BOX/IST@BOXFMT also sets its box format apart from FMT (BOX_FORMAT).

Every probe is a run of synth.synth_cached: kept in sim_build/synth/runs and
reused while the unit's RTL, the flow, the library and the clock are unchanged,
so an interrupted sweep resumes.  Writes OUT/results.json and OUT/table.md
(OUT = sim_build/precision).
"""
from __future__ import annotations

import argparse
import functools
import hashlib
import json
import math
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "synth"))
import libs  # noqa: E402
import sta  # noqa: E402
import synth  # noqa: E402
import timing  # noqa: E402

OUT = ROOT / "sim_build" / "precision"
UNITS = ["tni_ray_aabb2", "tni_ist_dp_mt", "tni_ist_dp_wt"]
# the T&I unit's parameters each unit's depth sets
TOP_PARAM = {"tni_ray_aabb2": "BOX_STAGES", "tni_ray_aabb1": "BOX_STAGES", "tni_ist_dp_mt": "IST_STAGES"}
TOP_UNIT = "tni_top_two"      # Moller-Trumbore, as tni_top defaults to


def rtl_digest() -> str:
    """A digest of the whole RTL, to name what a report was measured on."""
    h = hashlib.sha256()
    for p in sorted((ROOT / "rtl").rglob("*.v*")):
        h.update(p.relative_to(ROOT).as_posix().encode())
        h.update(p.read_bytes())
    return h.hexdigest()[:16]


def guess(unit: str, fmt: tuple[int, int]) -> int:
    """Where the search starts: the default depth, scaled for the IST by its segment
    count (the chain of tni_stages.vh: a quotient bit per fraction bit, plus 19 / 22)."""
    d = synth.default_stages(unit)
    if unit.startswith("tni_ist_dp"):
        fixed = 22 if unit.endswith("_wt") else 19
        return max(2, math.ceil(d * (fmt[1] + 1 + fixed) / (23 + 1 + fixed)))
    return d


def search(probe, start: int, cap: int = 64) -> tuple[int | None, dict]:
    """The least depth at which probe(depth) is True, assuming it stays True deeper."""
    seen: dict[int, bool] = {}

    def ok(s: int) -> bool:
        if s not in seen:
            seen[s] = probe(s)
        return seen[s]

    lo, hi = 1, start
    while not ok(hi):
        lo = hi + 1
        hi += 1
        if hi > cap:
            return None, seen
    step = 1               # down from there in steps of 1, 2, 4, ... to a failing depth
    while lo < hi:
        mid = max(lo, hi - step)
        if not ok(mid):
            lo = mid + 1
            break
        hi = mid
        step *= 2
    while lo < hi:         # then bisect
        mid = (lo + hi) // 2
        if ok(mid):
            hi = mid
        else:
            lo = mid + 1
    return hi, seen


def summary(r: dict) -> dict:
    t = r.get("timing")
    g, worst = sta.worst_group(t) if t else (None, None)
    return {k: r.get(k) for k in ("unit", "format", "stages", "params", "area_um2", "nand2_eq",
                                  "flip_flops", "storage_bits", "min_period_ns", "fmax_mhz",
                                  "seconds")} | {
        "worst_slack_ns": t["worst_slack_ns"] if t else None,
        "worst_path": f"{g}: {worst['start']} -> {worst['end']}" if worst else None}


def table_md(rep: dict) -> str:
    fo4 = rep["fo4_ns"]
    lines = [f"# What precision costs in time: {rep['lib']} ({rep['corner']}), {rep['clock_mhz']:g} MHz",
             "", f"FO4 = {fo4 * 1e3:.1f} ps. {rep['sta_assumptions']} ABC at "
             f"{rep['abc_margin']:.0%} of the period. RTL digest {rep['rtl']}.", "",
             "| unit | format | stages for the clock (= latency, cycles) | path ns | Fmax MHz | "
             "slack ns | FFs | area um2 | NAND2-eq | one stage less | probes |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for row in rep["rows"]:
        best = row["best"]
        less = row["one_less"]
        probes = ", ".join(f"{p['stages']}: {p['worst_slack_ns']:+.3f}" for p in row["probes"])
        if best is None:
            lines.append(f"| {row['unit']} | {row['format']} | none up to the cap | | | | | | | | {probes} |")
            continue
        lines.append(
            f"| {row['unit']} | {row['format']} | **{best['stages']}** | {best['min_period_ns']:.3f} | "
            f"{best['fmax_mhz']:.0f} | {best['worst_slack_ns']:+.3f} | {best['flip_flops']:,} | "
            f"{best['area_um2']:,.0f} | {best['nand2_eq']:,.0f} | "
            + (f"{less['min_period_ns']:.3f} ns, {less['flip_flops']:,} FFs" if less else "-")
            + f" | {probes} |")
    if rep.get("top"):
        lines += ["", f"The T&I unit ({TOP_UNIT}) at those depths "
                  f"({'timed, full flow' if rep['top_timed'] else 'area only, the quick hierarchical mapping'}):", "",
                  "| format | box format | storage | BOX_STAGES | IST_STAGES | area um2 | NAND2-eq | FFs | "
                  "storage bits | path ns | Fmax MHz |",
                  "|---|---|---|---|---|---|---|---|---|---|---|"]
        for t in rep["top"]:
            path = f"{t['min_period_ns']:.3f} | {t['fmax_mhz']:.0f}" if t.get("min_period_ns") else "- | -"
            p = t["params"]
            box = f"{p['BOX_EXP_W']}/{p['BOX_MAN_W']}" if "BOX_EXP_W" in p else t["format"]
            storage = f"quantized, k = {p['QUANT']}" if p.get("QUANT") else "packed" if p.get("PACKED") else "full"
            lines.append(f"| {t['format']} | {box} | {storage} | "
                         f"{p.get('BOX_STAGES')} | {p.get('IST_STAGES')} | "
                         f"{t['area_um2']:,.0f} | {t['nand2_eq']:,.0f} | {t['flip_flops']:,} | "
                         f"{t['storage_bits']:,} | {path} |")
    return "\n".join(lines) + "\n"


def search_unit(pair, lib_name: str, clock_mhz: float, t0: float) -> dict:
    """The search of one unit at one format (search()), every probe printed as it
    ends: the table's row."""
    unit, fmt = pair
    done: dict = {}

    def probe(stages):
        if stages not in done:
            r = synth.synth_cached(unit, fmt, stages, True, lib_name, clock_mhz, True)
            done[stages] = summary(r)
            print(f"  {unit} {fmt[0]}/{fmt[1]} at {stages} stages: {r['min_period_ns']:.3f} ns, "
                  f"slack {r['timing']['worst_slack_ns']:+.3f} "
                  + ("(kept)" if r["reused"] else f"({r['seconds']:.0f} s; {time.time() - t0:.0f} s so far)"),
                  flush=True)
        return done[stages]

    best, seen = search(lambda s: probe(s)["worst_slack_ns"] >= 0, guess(unit, fmt))
    b = probe(best) if best else None
    less = probe(best - 1) if best and (best - 1) in seen else None
    print(f"{unit:<15} {fmt[0]}/{fmt[1]:<3} " + (
        f"{best} stages: {b['min_period_ns']:.3f} ns, {b['flip_flops']:,} FFs, "
        f"{b['area_um2']:,.0f} um2" if b else "does not meet the clock up to the cap"), flush=True)
    return {"unit": unit, "format": f"{fmt[0]}/{fmt[1]}", "best": b, "one_less": less,
            "probes": [probe(s) for s in sorted(seen)]}


def top_run(job, lib_name: str, clock_mhz: float, timed: bool) -> dict:
    """The T&I unit at one format and the depths found for it."""
    fmt, params = job
    return summary(synth.synth_cached(TOP_UNIT, fmt, None, False, lib_name, clock_mhz, timed, params))


def parse_format(fs: str, flag: str) -> tuple[int, int]:
    try:
        e, m = (int(v) for v in fs.split("/"))
    except ValueError:
        raise SystemExit(f"precision: {flag}: {fs!r} is not EXP/MAN (for example 8/23)")
    if e < 2 or m < 1 or e + m + 1 > 32:
        raise SystemExit(f"precision: {flag}: {fs} does not fit a 32-bit word")
    return e, m


def parse_top_depths(text: str, fmts: list, formats: str) -> dict:
    """--top-depths FMT=BOX/IST[@BOXFMT][+packed|+qK],...: {(exp, man): the T&I unit's
    parameters}; @BOXFMT sets the box format apart from FMT (BOX_EXP_W, BOX_MAN_W),
    +packed the packed storage of nodes and triangles (PACKED), +qK quantized nodes
    with K-bit counts (PACKED, QUANT = K)."""
    given = {}
    for item in (i for i in text.split(",") if i):
        body, plus, storage = item.partition("+")
        quant = int(storage[1:]) if storage[:1] == "q" and storage[1:].isdigit() else 0
        if plus and storage != "packed" and not quant:
            raise SystemExit(f"precision: --top-depths: {item!r}: after + only 'packed' or qK (q8)")
        fs, _, depths = body.partition("=")
        depths, _, bfs = depths.partition("@")
        try:
            box, ist = (int(v) for v in depths.split("/"))
        except ValueError:
            raise SystemExit(f"precision: --top-depths: {item!r} is not FMT=BOX/IST (for example 8/23=6/25)")
        if box < 1 or ist < 1:
            raise SystemExit(f"precision: --top-depths: {item!r}: stage counts start at 1")
        fmt = parse_format(fs, "--top-depths")
        if fmt not in fmts:
            raise SystemExit(f"precision: --top-depths: {fs} is not one of --formats ({formats})")
        given[fmt] = {"BOX_STAGES": box, "IST_STAGES": ist}
        if bfs:
            be, bm = parse_format(bfs, "--top-depths")
            given[fmt] |= {"BOX_EXP_W": be, "BOX_MAN_W": bm}
        if plus:
            given[fmt]["PACKED"] = 1
        if quant:
            given[fmt]["QUANT"] = quant
    return given


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--lib", default=libs.DEFAULT, help=f"one of {', '.join(libs.LIBS)}")
    ap.add_argument("--formats", default="8/23,8/15,5/10")
    ap.add_argument("--units", default=",".join(UNITS))
    ap.add_argument("--clock-mhz", type=float, default=synth.CLOCK_MHZ)
    ap.add_argument("--no-top", action="store_true", help="skip the T&I unit")
    ap.add_argument("--time-top", action="store_true", help="time the T&I unit (full flow, slow)")
    ap.add_argument("--top-depths", default="",
                    help="FMT=BOX/IST[@BOXFMT],...: the T&I unit's depths at FMT, instead of the "
                         "search's; @BOXFMT: its box format apart (for example 8/23=5/30@5/10); "
                         "+packed: packed storage (8/17=7/30@6/9+packed); +qK: quantized nodes "
                         "(8/17=7/30@8/15+q8)")
    ap.add_argument("--out", default=str(OUT))
    a, lib = timing.parse_timed(ap)
    units = [u for u in a.units.split(",") if u]
    for u in units:
        if u not in synth.UNITS or synth.default_stages(u) is None:
            raise SystemExit(f"precision: {u!r} is not a pipelined unit of synth/synth.py")
    fmts = [parse_format(fs, "--formats") for fs in a.formats.split(",")]
    given = parse_top_depths(a.top_depths, fmts, a.formats)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    fo4 = sta.fo4_ns(a.lib, out)
    t0 = time.time()

    print(f"{a.lib}: {lib.corner}; {a.clock_mhz:g} MHz; {len(units)} units x {len(fmts)} formats, "
          f"{a.jobs} side by side")
    pairs = [(u, fmt) for fmt in fmts for u in units]
    rows: list = [None] * len(pairs)
    for i, row in timing.parallel(functools.partial(search_unit, lib_name=a.lib, clock_mhz=a.clock_mhz, t0=t0),
                                  pairs, a.jobs):
        rows[i] = row
    tops: list = []
    if not a.no_top:
        todo = []
        for fmt in fmts:
            params = given.get(fmt) or {TOP_PARAM[r["unit"]]: r["best"]["stages"] for r in rows
                                        if r["format"] == f"{fmt[0]}/{fmt[1]}" and r["best"]
                                        and r["unit"] in TOP_PARAM}
            if not params:
                print(f"  {TOP_UNIT} {fmt[0]}/{fmt[1]}: no depths (not searched, not in --top-depths); "
                      "left out", flush=True)
                continue
            print(f"  {TOP_UNIT} {fmt[0]}/{fmt[1]} {params} ...", flush=True)
            todo.append((fmt, params))
        tops = [None] * len(todo)
        for i, t in timing.parallel(functools.partial(top_run, lib_name=a.lib, clock_mhz=a.clock_mhz,
                                                      timed=a.time_top), todo, a.jobs):
            tops[i] = t
            print(f"{TOP_UNIT:<15} {t['format']:<5} {t['params']}: {t['area_um2']:,.0f} um2, "
                  f"{t['flip_flops']:,} FFs" + (f", {t['min_period_ns']:.3f} ns" if t.get("min_period_ns") else ""),
                  flush=True)
    rep = {"lib": a.lib, "corner": lib.corner, "clock_mhz": a.clock_mhz, "fo4_ns": fo4,
           "abc_margin": synth.ABC_MARGIN, "adders": synth.ADDERS, "rtl": rtl_digest(),
           "sta_assumptions": sta.ASSUMPTIONS, "search": __doc__.split("\n\n")[2].strip(),
           "rows": rows, "top": tops, "top_timed": a.time_top,
           "top_depths_given": {f"{e}/{m}": p for (e, m), p in given.items()}}
    (out / "results.json").write_text(json.dumps(rep, indent=2) + "\n")
    (out / "table.md").write_text(table_md(rep))
    print(f"wrote {out / 'results.json'}, {out / 'table.md'} ({time.time() - t0:.0f} s)")


if __name__ == "__main__":
    libs.run(main)
