# SPDX-License-Identifier: MIT
"""Line coverage of rtl/ from the Verilator benches.

    python -m tb.coverage [--skip-run] [--min PCT]     (make coverage)

Runs the unit benches (tb/blocks, tb/fp, tb/geom; Verilator) and the T&I unit's benches
(tb/tni/test_tni.py: every random-scene build of both architectures, watertight
5/10, bad rays, reset mid-frame) with TNI_COVERAGE=1: each Verilator model is
built apart with --coverage-line and every run writes its own data file
(tb/common/sim.py).  Debian's verilator_coverage merges them into lcov
(sim_build/coverage/coverage.info); the summary counts, per file of rtl/, the
lines with a coverage point and those reached, and lists every line never
reached (sim_build/coverage/report.md).  Exits non-zero when rtl/ as a whole is
below --min (default 95%).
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


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="coverage")
    ap.add_argument("--skip-run", action="store_true", help="merge the data already in sim_build/coverage/dat")
    ap.add_argument("--min", type=float, default=95.0, help="least line coverage of rtl/ in percent")
    a = ap.parse_args(argv)
    tool = shutil.which("verilator_coverage")
    if not tool:
        raise SystemExit("coverage: verilator_coverage not found (make setup installs Debian's verilator)")
    t0 = time.time()
    if not a.skip_run:
        if COVERAGE_DAT.exists():
            shutil.rmtree(COVERAGE_DAT)
        for tests, select in RUNS:
            print(f"coverage: {' '.join(tests)} -k '{select}', with line coverage", flush=True)
            r = subprocess.run([sys.executable, "-m", "pytest", "-q", "-n", "2", "-p", "no:cacheprovider", *tests,
                                "-k", select],
                               cwd=ROOT, env=dict(os.environ, TNI_COVERAGE="1"))
            if r.returncode != 0:
                raise SystemExit(f"coverage: the benches failed (pytest exit {r.returncode})")
    dats = sorted(COVERAGE_DAT.glob("*.dat"))
    if not dats:
        raise SystemExit(f"coverage: no coverage data in {COVERAGE_DAT}")
    info = OUT / "coverage.info"
    r = subprocess.run([tool, "--write-info", str(info), *map(str, dats)], capture_output=True, text=True)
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
    md = [f"# Line coverage of rtl/: {pct:.1f}% ({tot_hit} of {tot_pts} lines with a coverage point)", "",
          f"{len(dats)} simulation runs ({WHAT}), Verilator --coverage-line, "
          "merged by verilator_coverage.", "", "| file | lines | reached | % |", "|---|---|---|---|"]
    md += [f"| {f} | {n} | {h} | {100.0 * h / n:.1f} |" if n else f"| {f} | 0 | 0 | no coverage point |"
           for f, n, h in rows]
    md += ["", "## Lines never reached", ""] + [f"- {f}:{n}: `{t}`" for f, n, t in missed]
    (OUT / "report.md").write_text("\n".join(md) + "\n")
    never = [str(f) for f, n, _ in rows if n == 0]
    print(f"coverage: rtl/ {pct:.1f}% of {tot_pts} lines ({len(dats)} runs, {time.time() - t0:.0f} s); "
          f"{len(missed)} lines never reached; report {OUT / 'report.md'}")
    if never:
        print(f"coverage: no coverage point in {len(never)} files: {', '.join(never)}")
    return 0 if pct >= a.min else 1


if __name__ == "__main__":
    sys.exit(main())
