# SPDX-License-Identifier: MIT
"""Line and toggle coverage of rtl/ from the Verilator benches.

    python -m tb.coverage [--skip-run] [--min PCT]     (make coverage)

Runs the unit benches (tb/blocks, tb/fp, tb/geom; Verilator) and the T&I unit's benches
(tb/tni/test_tni.py: every random-scene build of both architectures, watertight
5/10, bad rays, reset mid-frame) with TNI_COVERAGE=1: each Verilator model is
built apart with --coverage-line --coverage-toggle and every run writes its own
data file (tb/common/sim.py).

Lines: Debian's verilator_coverage merges the line and branch points of every
run into lcov (sim_build/coverage/coverage.info); the report counts, per file of
rtl/, the lines with a coverage point and those reached, and lists every line
never reached.  Toggles: read from the data files here (the lcov form has no
place for them); a point is one direction (0->1 or 1->0) of one bit of one
signal of a module, reached when it happened in any instance of the module in
any run; the report counts them per file and names, per signal, the points never
reached.  Both in sim_build/coverage/report.md.  Exits non-zero when the line
coverage of rtl/ as a whole is below --min (default 95%); the toggle figure is
reported, not held to a floor.
"""
from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import time
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from tb.common.sim import COVERAGE_DAT  # noqa: E402

OUT = COVERAGE_DAT.parent
RTL = ROOT / "rtl"
# (test paths, pytest -k): Icarus runs write no coverage
RUNS = [(["tb/blocks", "tb/fp", "tb/geom"], "not icarus"),
        (["tb/tni/test_tni.py"], "random_scene or watertight or bad_rays or reset_mid_frame")]
WHAT = "; ".join(f"{' '.join(t)} -k '{k}'" for t, k in RUNS)


def lcov(info: Path) -> dict[Path, dict[int, int]]:
    """file -> line -> hits, from an lcov .info (the highest count per line)."""
    out: dict[Path, dict[int, int]] = defaultdict(dict)
    cur = None
    for ln in info.read_text().splitlines():
        if ln.startswith("SF:"):
            cur = Path(ln[3:]).resolve()
        elif ln.startswith("DA:") and cur is not None:
            line, hits = ln[3:].split(",")[:2]
            out[cur][int(line)] = max(out[cur].get(int(line), 0), int(hits))
    return out


def split_dat(dat: Path, lines_out: Path, toggles: dict[tuple[Path, str, int], dict[str, bool]]) -> None:
    """Copy ``dat``'s line and branch points to ``lines_out`` (for verilator_coverage)
    and merge its toggle points into ``toggles``: (file, signal, line) -> {point:
    reached}.  A point's record is ``C '<\\1key\\2value...>' count``; keys f (file), l
    (line), t (type), o (the point: ``name[bit]:0->1``), h (the instance)."""
    with open(dat, errors="replace") as src, open(lines_out, "w") as dst:
        for rec in src:
            if not rec.startswith("C '") or "\x01t\x02toggle" not in rec:
                dst.write(rec)
                continue
            body, _, count = rec.rpartition("' ")
            kv = dict(f.split("\x02", 1) for f in body[3:].split("\x01") if "\x02" in f)
            point = kv.get("o", "")
            key = (Path(kv.get("f", "")).resolve(), point.split("[")[0].split(":")[0], int(kv.get("l", 0)))
            pts = toggles.setdefault(key, {})
            pts[point] = pts.get(point, False) or int(count) > 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="coverage")
    ap.add_argument("--skip-run", action="store_true", help="merge the data already in sim_build/coverage/dat")
    ap.add_argument("--min", type=float, default=95.0, help="least line coverage of rtl/ in percent")
    ap.add_argument("--jobs", type=int, default=2, help="benches run side by side (pytest -n)")
    a = ap.parse_args(argv)
    if a.jobs < 1:
        raise SystemExit(f"coverage: --jobs {a.jobs} is not a positive count")
    tool = shutil.which("verilator_coverage")
    if not tool:
        raise SystemExit("coverage: verilator_coverage not found (make setup installs Debian's verilator)")
    t0 = time.time()
    if not a.skip_run:
        if COVERAGE_DAT.exists():
            shutil.rmtree(COVERAGE_DAT)
        for tests, select in RUNS:
            print(f"coverage: {' '.join(tests)} -k '{select}', with line and toggle coverage", flush=True)
            r = subprocess.run([sys.executable, "-m", "pytest", "-q", "-n", str(a.jobs), "-p", "no:cacheprovider", *tests,
                                "-k", select],
                               cwd=ROOT, env=dict(os.environ, TNI_COVERAGE="1"))
            if r.returncode != 0:
                raise SystemExit(f"coverage: the benches failed (pytest exit {r.returncode})")
    dats = sorted(COVERAGE_DAT.glob("*.dat"))
    if not dats:
        raise SystemExit(f"coverage: no coverage data in {COVERAGE_DAT}")
    toggles: dict[tuple[Path, str, int], dict[str, bool]] = {}
    line_dir = OUT / "lines"
    if line_dir.exists():
        shutil.rmtree(line_dir)
    line_dir.mkdir(parents=True)
    for d in dats:
        split_dat(d, line_dir / d.name, toggles)
    info = OUT / "coverage.info"
    r = subprocess.run([tool, "--write-info", str(info), *sorted(map(str, line_dir.glob("*.dat")))],
                       capture_output=True, text=True)
    if r.returncode != 0:
        raise SystemExit(f"coverage: verilator_coverage failed: {(r.stderr or r.stdout).strip()[-500:]}")
    data = lcov(info)
    rows, missed = [], []
    tot_pts = tot_hit = 0
    for f in sorted(RTL.rglob("*.v")):
        lines = data.get(f.resolve(), {})
        hit = sum(1 for h in lines.values() if h > 0)
        rows.append((f.relative_to(ROOT), len(lines), hit))
        tot_pts += len(lines)
        tot_hit += hit
        src = f.read_text().splitlines()
        missed += [(f.relative_to(ROOT), n, src[n - 1].strip() if n <= len(src) else "")
                   for n, h in sorted(lines.items()) if h == 0]
    pct = 100.0 * tot_hit / tot_pts if tot_pts else 0.0
    tog: dict[Path, list[int]] = defaultdict(lambda: [0, 0])
    tog_missed = []
    for (f, sig, line), pts in sorted(toggles.items()):
        if not f.is_relative_to(RTL.resolve()):
            continue
        tog[f][0] += len(pts)
        tog[f][1] += sum(pts.values())
        never = len(pts) - sum(pts.values())
        if never:
            tog_missed.append((f.relative_to(ROOT.resolve()), line, sig, never, len(pts)))
    tog_pts, tog_hit = sum(v[0] for v in tog.values()), sum(v[1] for v in tog.values())
    tog_pct = 100.0 * tog_hit / tog_pts if tog_pts else 0.0
    md = [f"# Coverage of rtl/: lines {pct:.1f}% ({tot_hit} of {tot_pts} lines with a coverage point), "
          f"toggles {tog_pct:.1f}% ({tog_hit} of {tog_pts} points)", "",
          f"{len(dats)} simulation runs ({WHAT}), Verilator --coverage-line --coverage-toggle; lines "
          "merged by verilator_coverage, toggles (one point per bit and direction of a module's "
          "signal, reached in any instance) by tb/coverage.py.", "",
          "| file | lines | reached | % | toggle points | reached | % |", "|---|---|---|---|---|---|---|"]
    for f, n, h in rows:
        tp, th = tog.get((ROOT / f).resolve(), [0, 0])
        md.append(f"| {f} | {n} | {h} | {f'{100.0 * h / n:.1f}' if n else '-'} | {tp} | {th} | "
                  f"{f'{100.0 * th / tp:.1f}' if tp else '-'} |")
    md += ["", "## Lines never reached", ""] + [f"- {f}:{n}: `{t}`" for f, n, t in missed]
    md += ["", "## Signals with toggle points never reached (points never reached of the signal's)", ""]
    md += [f"- {f}:{line} `{sig}`: {never} of {n}" for f, line, sig, never, n in tog_missed]
    (OUT / "report.md").write_text("\n".join(md) + "\n")
    never = [str(f) for f, n, _ in rows if n == 0]
    print(f"coverage: rtl/ lines {pct:.1f}% of {tot_pts} ({len(missed)} never reached), toggles "
          f"{tog_pct:.1f}% of {tog_pts} points ({len(tog_missed)} signals not fully toggled); "
          f"{len(dats)} runs, {time.time() - t0:.0f} s; report {OUT / 'report.md'}")
    if never:
        print(f"coverage: no line coverage point in {len(never)} files: {', '.join(never)}")
    return 0 if pct >= a.min else 1


if __name__ == "__main__":
    sys.exit(main())
