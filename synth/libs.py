# SPDX-License-Identifier: MIT
"""The standard-cell libraries the flow maps onto, read from ../shared/liberty.

Two real libraries with timing (see ../shared/liberty/MANIFEST.md): Nangate
FreePDK45 typical (the default) and SkyWater SKY130 HD typical.  They are read
where they are, never copied into the project: `liberty()` checks the .gz
against SHA256SUMS and unpacks it once into sim_build/synth/lib/ (ABC and
OpenSTA read plain files).  Without ../shared the flow stops with one line
saying so; tests that need a library skip.
"""
from __future__ import annotations

import gzip
import hashlib
import os
import re
import sys
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
LIBERTY_DIR = ROOT.parent / "shared" / "liberty"
UNPACKED = ROOT / "sim_build" / "synth" / "lib"


@dataclass(frozen=True)
class Lib:
    name: str
    file: str            # in LIBERTY_DIR
    corner: str
    nand2: str           # the cell gate counts are given in (area / its area)
    inv: str             # the FO4 inverter
    buf: str             # the driving cell of every input port
    buf_pins: tuple      # its (input, output) pins, for `insbuf`
    tie: tuple           # (low cell, its pin, high cell, its pin), for `hilomap`
    dff: str             # the flip-flop a stored bit would be, for the register-file bound
    wire_load: str       # the library's own default wire-load model, set explicitly
    # SRAM estimate of storage bits: bit-cell area x (1 + periphery overhead)
    bitcell_um2: float
    bitcell_source: str
    sram_overhead: float = 0.5
    node_nm: int = 0     # the process node, for carrying an area to another node


LIBS = {
    "nangate45": Lib(
        "nangate45", "nangate45_typ.lib.gz", "FreePDK45 Nangate typical, 1.10 V, 25 C",
        "NAND2_X1", "INV_X1", "BUF_X1", ("A", "Z"), ("LOGIC0_X1", "Z", "LOGIC1_X1", "Z"),
        "DFF_X1", "5K_hvratio_1_1",
        0.346, "45 nm 6T cell of Mistry et al., IEDM 2007 (Intel 45 nm HKMG); "
               "FreePDK45 has no SRAM cell", node_nm=45),
    "sky130hd": Lib(
        "sky130hd", "sky130hd_tt.lib.gz", "SKY130 sky130_fd_sc_hd tt, 1.80 V, 25 C",
        "sky130_fd_sc_hd__nand2_1", "sky130_fd_sc_hd__inv_1", "sky130_fd_sc_hd__buf_1",
        ("A", "X"), ("sky130_fd_sc_hd__conb_1", "LO", "sky130_fd_sc_hd__conb_1", "HI"),
        "sky130_fd_sc_hd__dfxtp_1", "Small",
        2.0, "an assumed round figure for a 130 nm 6T cell, not a checked one", node_nm=130),
}
DEFAULT = "nangate45"


class LibraryMissing(SystemExit):
    """The liberty files are not there; str() is one line."""


def run(main) -> None:
    """A flow's entry point: a missing library is one line on stderr and exit 2."""
    try:
        main()
    except LibraryMissing as e:
        print(e, file=sys.stderr)
        sys.exit(2)


def get(name: str) -> Lib:
    if name not in LIBS:
        raise SystemExit(f"LIB={name!r}: expected one of {', '.join(LIBS)}")
    return LIBS[name]


def available() -> bool:
    return all((LIBERTY_DIR / lib.file).exists() for lib in LIBS.values())


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def liberty(name: str) -> Path:
    """The plain liberty file of library ``name`` (unpacked once, checked)."""
    lib = get(name)
    src = LIBERTY_DIR / lib.file
    if not src.exists():
        raise LibraryMissing(f"liberty: {src} not found (the libraries are read from "
                             f"../shared/liberty, see its MANIFEST.md)")
    out = UNPACKED / lib.file.removesuffix(".gz")
    if out.exists() and out.stat().st_mtime >= src.stat().st_mtime:
        return out
    sums = LIBERTY_DIR / "SHA256SUMS"
    if sums.exists():
        want = {f: h for h, f in (ln.split() for ln in sums.read_text().splitlines() if ln.strip())}
        if lib.file in want and want[lib.file] != _sha256(src):
            raise LibraryMissing(f"liberty: {src} does not match {sums}")
    UNPACKED.mkdir(parents=True, exist_ok=True)
    tmp = out.with_suffix(f".{os.getpid()}.tmp")     # two flows may unpack it at once
    with gzip.open(src, "rb") as fi, open(tmp, "wb") as fo:
        while block := fi.read(1 << 20):
            fo.write(block)
    tmp.replace(out)
    return out


_CELLS: dict = {}


def _cell_index(path: Path) -> dict:
    """cell name -> its liberty text (header to the next cell's), one pass per file."""
    idx = _CELLS.get(path)
    if idx is None:
        text = path.read_text()
        heads = list(re.finditer(r'^\s*cell\s*\(\s*"?([^")\s]+)"?\s*\)\s*\{', text, re.M))
        idx = _CELLS[path] = {
            m.group(1): text[m.end():heads[i + 1].start() if i + 1 < len(heads) else len(text)]
            for i, m in enumerate(heads)}
    return idx


def _cell_text(path: Path, cell: str) -> str:
    body = _cell_index(path).get(cell)
    if body is None:
        raise SystemExit(f"liberty: no cell {cell} in {path}")
    return body


def has_cell(path: Path, cell: str) -> bool:
    return cell in _cell_index(path)


def is_sequential(path: Path, cell: str) -> bool:
    """A flip-flop (an ff group) or latch of the library."""
    return bool(re.search(r"\b(ff|latch)\s*\(", _cell_text(path, cell)))


def cell_area(path: Path, cell: str) -> float:
    """The area of ``cell`` as the liberty file states it."""
    m = re.search(r"\barea\s*:\s*([\d.]+)", _cell_text(path, cell))
    if not m:
        raise SystemExit(f"liberty: cell {cell} has no area in {path}")
    return float(m.group(1))


def pin_capacitance(path: Path, cell: str, pin: str) -> float:
    """The input capacitance of ``cell``'s ``pin``, in the library's load unit."""
    body = _cell_text(path, cell)
    m = re.search(r'\bpin\s*\(\s*"?' + re.escape(pin) + r'"?\s*\)\s*\{[^}]*?\bcapacitance\s*:\s*([\d.]+)',
                  body, re.S)
    if not m:
        raise SystemExit(f"liberty: no capacitance for {cell}/{pin} in {path}")
    return float(m.group(1))


def one_in_one_out(path: Path, cell: str) -> tuple[str, str]:
    """(input pin, output pin) of a one-input cell (an inverter, a buffer)."""
    pins = re.findall(r'\bpin\s*\(\s*"?(\w+)"?\s*\)\s*\{(.*?)direction\s*:\s*"?(\w+)',
                      _cell_text(path, cell), re.S)
    ins = [p for p, _, d in pins if d == "input"]
    outs = [p for p, _, d in pins if d == "output"]
    if len(ins) != 1 or len(outs) != 1:
        raise SystemExit(f"liberty: {cell} is not a one-input, one-output cell")
    return ins[0], outs[0]
