# SPDX-License-Identifier: MIT
"""How cost grows as work grows (issue 14): the forest generator scaled from about
10K to 2M triangles, its primary rays at one resolution (--tri-res), and the
default forest at resolutions from 256x144 to 1920x1080 (--res), every frame
through the T&I unit under Verilator (the bench's default build, Table 1's
configuration) with every hit checked against the golden model.

Per point: the triangles, the BVH's build seconds, the model's seconds per frame
(one process, the same rays and scene), the RTL simulation's seconds per frame
(and the whole run's, the model checking beside it), the unit's MRPS at 500 MHz
and its tightest bound, TRV passes, triangle tests and DRAM bytes per ray, and the
mismatches.  Then the growth each follows: the exponent of a least-squares line
on log-log axes (the build against n, beside the exponent n log n has over the
same n; the model and the simulation against rays x passes).  Writes
OUT/scaling.json, scaling.md and scaling.png (OUT: sim_build/bench); finished
points are kept in OUT/scaling-cache, keyed by the scene file, the resolution,
the build and the sources a frame depends on (tb/tni/sweep.py source_digest), so
an interrupted run resumes (--fresh: time every point again).

The forest of about n triangles: the generator's trees, leaves per crown and
ground grid each scaled by sqrt(n / 175K) (1: scenes/forest.toml itself), in the
same clearing, under the same camera and lights: a denser, finer forest.

    python bench/scaling.py [--tris 10e3,30e3,100e3,175e3,500e3,1e6,2e6] [--tri-res 640x360]
                            [--res 256x144,640x360,1280x720,1920x1080] [--arch two|single]
                            [--fronts N] [--out DIR] [--fresh]
"""
from __future__ import annotations

import argparse
import hashlib
import json
import math
import os
import platform
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

from model import procedural  # noqa: E402
from model.accuracy import JobCache  # noqa: E402
from model.cli import UsageError, parse_res  # noqa: E402
from model.scene import SceneError  # noqa: E402
from tb.tni.host import ARCH_PARAM, FRONTS, RtlConfig  # noqa: E402
from tb.tni.sweep import CLOCK_MHZ, frame, source_digest  # noqa: E402

FOREST = ROOT / "scenes" / "forest.toml"
# the forest generator's defaults (model/procedural.py forest), the ones scaled
SCALED = {"trees": 52, "leaves": 2850, "ground": 110}


def forest_params(n: float) -> dict:
    """The generator's parameters for a forest of about n triangles (empty: the
    default forest, whose count is within 1% of n)."""
    base = procedural.COUNTS["forest"]()
    if abs(n / base - 1) < 0.01:
        return {}

    def params(s):
        return {k: max(1, round(v * s)) for k, v in SCALED.items()}
    lo, hi = 0.0, 2 * math.sqrt(n / base) + 1     # the count grows with s: bisect for n
    for _ in range(40):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if procedural.COUNTS["forest"](**params(mid)) < n else (lo, mid)
    return params(hi)


def forest_file(params: dict, folder: Path) -> Path:
    """scenes/forest.toml with the generator's parameters set (its own file under
    folder, named by its triangle count); the file itself for no parameters."""
    if not params:
        return FOREST
    n = procedural.COUNTS["forest"](**params)
    text = FOREST.read_text() + "\n[mesh.params]\n" + "".join(f"{k} = {v}\n" for k, v in params.items())
    path = folder / f"forest-{n}.toml"
    path.parent.mkdir(parents=True, exist_ok=True)
    if not path.is_file() or path.read_text() != text:
        path.write_text(text)
    return path


def point(path: Path, res, cfg: RtlConfig, sweep: str, cache: JobCache, digest: str, fresh: bool) -> dict:
    """One frame through the RTL with the model timed beside it (sweep.frame), the
    cache's where it has it."""
    key = ("scaling", hashlib.sha1(path.read_bytes()).hexdigest(), list(res), repr(cfg), digest)
    row = None if fresh else cache.get(*key, model=False)
    if row is None:
        row = frame(str(path), res, cfg, trace=False, model_time=True)
        row.pop("first_mismatches", None)
        row.pop("per_kind", None)
        cache.put(row, *key, model=False)
    return {**row, "sweep": sweep}


def slope(xs, ys) -> float | None:
    """The exponent of y against x: the slope of a least-squares line through
    (log x, log y); None with fewer than two distinct positive x."""
    pts = [(math.log(x), math.log(y)) for x, y in zip(xs, ys) if x > 0 and y > 0]
    if len({p[0] for p in pts}) < 2:
        return None
    lx, ly = np.array(pts).T
    return float(np.polyfit(lx, ly, 1)[0])


def growth(rows: list[dict]) -> list[tuple[str, float | None, str]]:
    """(what, exponent, against what) for the figures the issue names; a frame
    both sweeps hold (the default forest at the triangle sweep's resolution)
    counts once."""
    tri = [r for r in rows if r["sweep"] == "triangles"]
    n = [r["triangles"] for r in tri]
    rows = list({(r["triangles"], r["resolution"]): r for r in rows}.values())
    work = [r["rays"] * r["passes_per_ray"] for r in rows]
    out = [("BVH build s", slope(n, [r["bvh_build_s"] for r in tri]), "n"),
           ("n log n itself", slope(n, [x * math.log(x) for x in n]), "n"),
           ("model s per frame", slope(work, [r["model_s"] for r in rows]), "rays x passes"),
           ("RTL simulation s per frame", slope(work, [r["sim_wall_s"] for r in rows]), "rays x passes"),
           ("RTL simulation s per frame", slope([r["cycles"] for r in rows], [r["sim_wall_s"] for r in rows]),
            "cycles"),
           ("TRV passes per ray", slope(n, [r["passes_per_ray"] for r in tri]), "n"),
           ("MRPS", slope(n, [r["mrps"] for r in tri]), "n"),
           ("DRAM bytes per ray", slope(n, [r["dram_bytes_per_ray"] for r in tri]), "n")]
    return out


def line(r: dict) -> str:
    return (f"  {r['triangles']:>9,} tris {r['resolution']:>9}: build {r['bvh_build_s']:6.1f} s, "
            f"model {r['model_s']:6.1f} s, RTL sim {r['sim_wall_s']:6.0f} s "
            f"({r['cycles_per_wall_s'] / 1e3:.0f}K cycles/s); {r['mrps']:6.2f} MRPS "
            f"({r['tightest_bound']} {100 * r['utilisation']:.0f}%), {r['passes_per_ray']:.1f} passes, "
            f"{r['dram_bytes_per_ray']:.0f} DRAM B per ray, {r['mismatches']} mismatches")


COLUMNS = ("sweep", "triangles", "resolution", "rays", "BVH build s", "model s", "RTL sim s", "RTL run s",
           "MRPS", "bound", "passes/ray", "tri tests/ray", "DRAM B/ray", "mismatches")


def table_md(rows: list[dict], grow, meta: dict) -> str:
    c = meta["config"]
    out = [f"# How cost grows: the forest, {c['arch']} unit ({c['n_trv']} TRV, {c['n_ist']} IST), "
           f"{meta['dram']}, {CLOCK_MHZ:g} MHz", "",
           f"Machine: {meta['machine']}, {meta['cpus']} CPUs; Verilator; the model on one process.", "",
           "| " + " | ".join(COLUMNS) + " |", "|" + "---|" * len(COLUMNS)]
    for r in rows:
        out.append(f"| {r['sweep']} | {r['triangles']:,} | {r['resolution']} | {r['rays']:,} | "
                   f"{r['bvh_build_s']:.1f} | {r['model_s']:.1f} | {r['sim_wall_s']:.0f} | {r['rtl_run_s']:.0f} | "
                   f"{r['mrps']:.2f} | {r['tightest_bound']} {100 * r['utilisation']:.0f}% | "
                   f"{r['passes_per_ray']:.2f} | {r['tri_tests_per_ray']:.2f} | {r['dram_bytes_per_ray']:.1f} | "
                   f"{r['mismatches']} |")
    out += ["", "| grows as | exponent | against |", "|---|---|---|"]
    out += [f"| {what} | {'-' if k is None else f'{k:.2f}'} | {x} |" for what, k, x in grow]
    return "\n".join(out) + "\n"


# ------------------------------------------------------------------ the plot

COLOURS = [(50, 110, 190), (200, 90, 40), (60, 150, 80), (150, 80, 160)]


def _loglog(d, box, title: str, series: dict[str, list[tuple[float, float]]], xlabel: str):
    """One panel: every series on log-log axes, a line and dots each, a tick and
    label at every power of ten in range, the series named in its colour."""
    x0, y0, pw, ph = box
    pts = [p for s in series.values() for p in s if p[0] > 0 and p[1] > 0]
    L, R, T, B = x0 + 56, x0 + pw - 16, y0 + 24, y0 + ph - 44
    d.text((x0 + 8, y0 + 4), title, fill="black")
    d.rectangle((L, T, R, B), outline="black")
    d.text((L + (R - L) // 2 - 3 * len(xlabel), B + 24), xlabel, fill="black")
    if not pts:
        return
    lo = [math.floor(math.log10(min(p[k] for p in pts))) for k in (0, 1)]
    hi = [math.ceil(math.log10(max(p[k] for p in pts))) for k in (0, 1)]
    hi = [h if h > l_ else l_ + 1 for l_, h in zip(lo, hi)]

    def xy(p):
        return (L + (R - L) * (math.log10(p[0]) - lo[0]) / (hi[0] - lo[0]),
                B - (B - T) * (math.log10(p[1]) - lo[1]) / (hi[1] - lo[1]))
    for e in range(lo[0], hi[0] + 1):
        x = xy((10.0 ** e, 10.0 ** lo[1]))[0]
        d.line((x, B, x, B + 4), fill="black")
        d.text((x - 10, B + 8), f"1e{e}", fill="black")
    for e in range(lo[1], hi[1] + 1):
        y = xy((10.0 ** lo[0], 10.0 ** e))[1]
        d.line((L - 4, y, L, y), fill="black")
        d.text((x0 + 8, y - 5), f"1e{e}", fill="black")
    for k, (name, s) in enumerate(series.items()):
        c = COLOURS[k % len(COLOURS)]
        s = sorted(p for p in s if p[0] > 0 and p[1] > 0)
        if len(s) > 1:
            d.line([xy(p) for p in s], fill=c, width=2)
        for p in s:
            x, y = xy(p)
            d.ellipse((x - 3, y - 3, x + 3, y + 3), fill=c)
        d.text((L + 6, T + 4 + 12 * k), name, fill=c)


def plot(rows: list[dict], path: Path, panel=(480, 340)):
    """scaling.png: against triangles (top) and against rays (bottom), the wall
    times (left) and the unit's figures per ray (right)."""
    from PIL import Image, ImageDraw
    tri = [r for r in rows if r["sweep"] == "triangles"]
    res = [r for r in rows if r["sweep"] == "resolution"]
    im = Image.new("RGB", (2 * panel[0], 2 * panel[1] + 24), "white")
    d = ImageDraw.Draw(im)
    span = (f"{min(r['triangles'] for r in tri):,} to {max(r['triangles'] for r in tri):,} triangles (top)"
            if tri else "no triangle sweep (top)")
    span += (f", {res[0]['resolution']} to {res[-1]['resolution']} (bottom)" if res else ", no resolution sweep")
    d.text((8, 6), f"How cost grows, log-log: the forest from {span}", fill="black")

    def s(rs, xk, yk):
        return [(r[xk], r[yk]) for r in rs]
    panels = [
        (f"wall seconds against triangles ({tri[0]['resolution'] if tri else '-'})",
         {"BVH build": s(tri, "triangles", "bvh_build_s"), "model frame": s(tri, "triangles", "model_s"),
          "RTL simulation": s(tri, "triangles", "sim_wall_s")}, "triangles"),
        ("the unit against triangles",
         {"MRPS": s(tri, "triangles", "mrps"), "TRV passes/ray": s(tri, "triangles", "passes_per_ray"),
          "DRAM bytes/ray": s(tri, "triangles", "dram_bytes_per_ray")}, "triangles"),
        (f"wall seconds against rays ({res[0]['triangles']:,} triangles)" if res else "wall seconds against rays",
         {"model frame": s(res, "rays", "model_s"), "RTL simulation": s(res, "rays", "sim_wall_s")}, "rays"),
        ("the unit against rays",
         {"MRPS": s(res, "rays", "mrps"), "TRV passes/ray": s(res, "rays", "passes_per_ray"),
          "DRAM bytes/ray": s(res, "rays", "dram_bytes_per_ray")}, "rays")]
    for k, (title, series, xlabel) in enumerate(panels):
        _loglog(d, ((k % 2) * panel[0], 24 + (k // 2) * panel[1], *panel), title, series, xlabel)
    im.save(path)


# ------------------------------------------------------------------ main

def floats(text: str, what: str) -> list[float]:
    try:
        out = [float(x) for x in text.split(",") if x]
    except ValueError:
        raise UsageError(f"{what} {text!r}: expected a comma list of numbers") from None
    if not out or min(out) < 1000 or not all(math.isfinite(x) for x in out):
        raise UsageError(f"{what} {text!r}: expected triangle counts of at least 1000")
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--tris", default="10e3,30e3,100e3,175e3,500e3,1e6,2e6",
                    help="forests of about these triangle counts (comma list)")
    ap.add_argument("--tri-res", default="640x360", help="the resolution of the triangle sweep")
    ap.add_argument("--res", default="256x144,640x360,1280x720,1920x1080",
                    help="the resolutions of the default forest (comma list; '' for none)")
    ap.add_argument("--arch", default="two", choices=list(ARCH_PARAM))
    ap.add_argument("--fronts", type=int, default=FRONTS)
    ap.add_argument("--out", default=str(ROOT / "sim_build" / "bench"))
    ap.add_argument("--fresh", action="store_true", help="time every point again (ignore the cache)")
    a = ap.parse_args(argv)
    what = ""
    try:
        tris = floats(a.tris, "--tris") if a.tris else []
        what = "--tri-res: "
        tri_res = parse_res(a.tri_res or "none")
        what = "--res: "
        resolutions = [parse_res(r) for r in a.res.split(",") if r]
        what = "--fronts: "
        cfg = RtlConfig(arch=a.arch, fronts=a.fronts)
        cfg.check()
    except (ValueError, UsageError) as e:
        print(f"scaling: {what}{e}", file=sys.stderr)
        return 2
    if not tris and not resolutions:
        print("scaling: nothing to run: --tris and --res are both empty", file=sys.stderr)
        return 2
    out = Path(a.out)
    cache = JobCache(out / "scaling-cache")
    digest = source_digest()
    jobs = [("triangles", forest_file(forest_params(n), out / "scaling-scenes"), tri_res) for n in tris]
    jobs += [("resolution", FOREST, r) for r in resolutions]
    print(f"scaling: {len(jobs)} frames through the RTL ({cfg.arch}, N_TRV={cfg.n_trv}, every hit checked)",
          flush=True)
    rows = []
    t0 = time.time()
    for k, (sweep, path, res) in enumerate(jobs):
        print(f"[{k + 1}/{len(jobs)}] {path.stem} {res[0]}x{res[1]} ({time.time() - t0:.0f} s so far)", flush=True)
        try:
            rows.append(point(path, res, cfg, sweep, cache, digest, a.fresh))
        except (ValueError, UsageError, SceneError) as e:       # a forest too large for the unit
            print(f"scaling: {path.stem} {res[0]}x{res[1]}: {e}", file=sys.stderr)
            return 2
        print(line(rows[-1]), flush=True)
    grow = growth(rows)
    print("growth (exponent of a log-log fit):")
    for what, k, x in grow:
        print(f"  {what:<28} ~ ({x})^{'-' if k is None else f'{k:.2f}'}")
    from tb.tni import dram
    meta = {"machine": platform.machine(), "cpus": os.cpu_count(), "python": platform.python_version(),
            "dram": dram.describe(dram.preset(cfg.dram), cfg),
            "config": {"arch": cfg.arch, "n_trv": cfg.n_trv, "n_ist": cfg.n_ist, "slots": cfg.slots,
                       "fronts": cfg.fronts, "format": cfg.fmt.name}}
    out.mkdir(parents=True, exist_ok=True)
    (out / "scaling.json").write_text(json.dumps({"meta": meta, "points": rows,
                                                  "growth": [{"what": w, "exponent": k, "against": x}
                                                             for w, k, x in grow]},
                                                 indent=2, default=float) + "\n")
    (out / "scaling.md").write_text(table_md(rows, grow, meta))
    plot(rows, out / "scaling.png")
    bad = sum(r["mismatches"] for r in rows)
    print(f"scaling: wrote {out / 'scaling.json'}, scaling.md, scaling.png; {bad} mismatches "
          f"in {len(rows)} frames ({time.time() - t0:.0f} s)")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
