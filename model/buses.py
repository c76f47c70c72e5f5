# SPDX-License-Identifier: MIT
"""The internal stream buses of the T&I unit, the step-trace kinds and actions,
the counter indices and the rounding modes: the one definition.

Every bus is a list of fields packed LSB first.  A width is a linear expression
in the RTL's parameters (``W`` float bits, ``SW`` slot bits, ``ST_W`` step-state
bits, ``TAG_W`` job-tag bits) or in the total of a bus defined above it.
``verilog_headers`` turns this table into ``rtl/include/tni_bus*.vh``: an offset
``<P>_<FIELD>`` and a width ``<P>_<FIELD>_BITS`` per field and ``<BUS>_BITS``
per bus, which the RTL slices with (``x[RB_ORG +: RB_ORG_BITS]``), never with
numbers.  A test checks the file is current and another reorders fields here
and runs the RTL on the result, so the RTL follows this table.

Kinds and actions come from model/traverse.py and rounding modes from
model/fp.py, so the RTL, the model and the bench name them alike.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from . import fp, layout
from . import traverse as T

# each generated include and the parameters its including module must define
HEADERS = {"tni_bus.vh": ("W",), "tni_bus_tok.vh": ("W", "SW", "ST_W"),
           "tni_bus_ist.vh": ("W", "TAG_W", "LANE_W"), "tni_bus_ray.vh": ("W", "BW")}
SYMBOLS = {
    "W": "float bits, EXP_W + MAN_W + 1",
    "BW": "box-format float bits, BOX_EXP_W + BOX_MAN_W + 1",
    "SW": "slot index bits",
    "ST_W": "step-state bits of the architecture (its S<n> bus)",
    "TAG_W": "job tag bits, {TRV, slot}",
    "LANE_W": "IST lane index bits (1 with one lane)",
}


@dataclass(frozen=True)
class BusField:
    name: str
    width: str     # linear expression, e.g. "3 * W", "32", "JRAY_BITS"
    doc: str = ""


@dataclass(frozen=True)
class Bus:
    name: str      # total width localparam is <NAME>_BITS
    prefix: str    # field localparams are <PREFIX>_<FIELD>
    fields: tuple[BusField, ...]
    doc: str
    header: str = "tni_bus.vh"   # the generated include it lives in (HEADERS)

    def field(self, name: str) -> BusField:
        for f in self.fields:
            if f.name == name:
                return f
        raise KeyError(name)


F = BusField

RAY = Bus("RAY", "RB", (
    F("id", "32", "ray id"), F("any", "1", "any-hit (shadow) ray"),
    F("k", "6", "watertight axes {kz, ky, kx}"),
    F("org", "3 * W"), F("dir", "3 * W"), F("inv", "3 * BW", "1/dir from the host, box format"),
    F("tmin", "W"), F("tmax", "W"), F("shear", "3 * W", "watertight shear constants"),
    F("borg_min", "3 * BW", "org rounded up into the box format: the min planes' origin"),
    F("borg_max", "3 * BW", "org rounded down into the box format: the max planes' origin"),
    F("btmin", "BW", "tmin rounded down, box format"),
    F("btmax", "BW", "tmax rounded up, box format")),
    "ray, as the host hands it to the unit (FIFO#2): the triangle format's fields (W bits "
    "each) and the box format's (BW bits)", "tni_bus_ray.vh")

HIT = Bus("HIT", "HB", (
    F("id", "32"), F("hit", "1"), F("prim", "32", "source primitive id, NULL on a miss"),
    F("t", "W", "+inf on a miss"), F("u", "W", "0 on a miss"), F("v", "W", "0 on a miss")),
    "hit, out of the unit")

TRACE = Bus("TR", "TB", (
    F("ray", "32", "ray id"), F("kind", "3", "K_*"),
    F("node", "32", "node, or first primitive (IST step)"),
    F("hits", "8", "box-hit bits, or primitive count (IST step)"), F("act", "8", "A_* bits"),
    F("next", "32", "next node, NULL if none"), F("npop", "8", "entries removed by a pop")),
    "step trace record (observation only; the bench writes it out)")

JRAY = Bus("JRAY", "JR", (
    F("org", "3 * W"), F("dir", "3 * W"), F("k", "6"), F("shear", "3 * W"), F("tmin", "W"),
    F("tmax", "W", "tmax when the job is sent"), F("has", "1", "the ray already has a hit"),
    F("any", "1")),
    "the ray of an intersection job: what the IST queues beside the primitive list")

JLIST = Bus("JLIST", "JL", (
    F("first", "32", "first primitive"),
    F("count", "17", "primitives (merged lists reach 2 * 65535)")),
    "the primitive list of an intersection job: what the IST's sequencer walks")

JOB = Bus("JOB", "JB", (F("ray", "JRAY_BITS"), F("list", "JLIST_BITS")),
          "intersection job, TRV -> IST (the slot, then the TRV index, go above JOB_BITS)")

RES = Bus("RES", "XB", (
    F("found", "1"), F("prim", "32"), F("t", "W"), F("u", "W"), F("v", "W")),
    "intersection result, IST -> TRV (the slot goes above RES_BITS)")

IST_USER = Bus("ISTU", "IU", (
    F("prim", "32", "source primitive id"), F("last", "1", "last triangle of its job"),
    F("any", "1"), F("tag", "TAG_W"),
    F("lane", "LANE_W", "the IST lane of its job (the accept stage keeps a best hit per lane)")),
    "what rides with a triangle through the IST datapath", "tni_bus_ist.vh")

TOKEN = Bus("TOK", "TK", (
    F("cur", "32", "node the ray comes up from (backtrack)"),
    F("state", "ST_W", "the architecture's step state (S<n> bus); all zeros = first visit"),
    F("node", "32", "node to fetch"), F("slot", "SW", "ray-buffer slot")),
    "token of a ray in flight in a TRV: circulates through the node L1 (as its user bits), "
    "the step pipeline and FIFO#0", "tni_bus_tok.vh")

STATE_TWO = Bus("S2", "S2", (F("bt", "1", "backtrack pass"),),
                "step state of the two-AABB TRV")

STATE_SINGLE = Bus("S1", "S1", (
    F("bt", "1", "backtrack pass"), F("st", "2", "ST1_*: which of the ray's passes at a node")),
    "step state of the single-pipeline TRV")

STATE_PAPER = Bus("SP", "SP", (
    F("bt", "1", "backtrack pass"), F("st", "2", "ST1_*: which of the ray's passes at a node"),
    F("lc", "32", "the node's left child (LCHD, RCHD, POST; a climb: our left sibling)"),
    F("par", "32", "the node's parent, from its TRV pass (a POST's pop climbs there)"),
    F("hl", "1", "the LCHD hit"), F("hr", "1", "the RCHD hit"),
    F("tl", "32", "the LCHD entry distance (box format, low bits)"),
    F("tr", "32", "the RCHD entry distance")),
    "step state of the paper-style single-pipeline TRV: the ray's per-state data rides "
    "with its token (FIFO#0, the continuation, the sub-pipelines)")

META_TWO = Bus("M2", "M2", (
    F("rnum", "16"), F("lnum", "16"), F("par", "32"), F("rch", "32"), F("lch", "32")),
    "two-BVH node fields that ride with a token through the dual ray-AABB pipeline")

META_SINGLE = Bus("M1", "M1", (
    F("par", "32"), F("count", "8"), F("child", "32"),
    F("lc", "32", "the slot's left child (rb_child), read at C"),
    F("nearl", "1", "the slot's LCHD entry <= its RCHD entry, compared at C"),
    F("hl", "1", "the slot's LCHD hit"), F("hr", "1", "the slot's RCHD hit"),
    F("first", "1", "the slot's next TRV pass is its first")),
    "classic node fields that ride with a token through the ray-AABB pipeline, and the "
    "slot's own state read at C (only this token's stage D changes it)")

META_PAPER = Bus("MP", "MP", (
    F("par", "32"), F("count", "8"), F("child", "32"),
    F("nearl", "1", "the token's LCHD entry <= its RCHD entry, compared in sub-pipeline 2"),
    F("first", "1", "the slot's next TRV pass is its first")),
    "classic node fields that ride with a token from sub-pipeline 2 of the paper-style "
    "TRV through its ray-AABB sub-pipeline to the decision")

BUSES = (RAY, HIT, TRACE, JRAY, JLIST, JOB, RES, IST_USER, TOKEN, STATE_TWO, STATE_SINGLE,
         STATE_PAPER, META_TWO, META_SINGLE, META_PAPER)



@dataclass(frozen=True)
class Arch:
    value: int               # tni_top's / tni_trv's ARCH
    step: str                # its step module
    state: Bus               # its token state
    node: layout.Record      # the node record its L1 fetches
    counters: tuple[str, ...]   # the counters its step module keeps (besides CORE_COUNTERS)


ARCHS = {
    "two": Arch(0, "tni_step_two", STATE_TWO, layout.TWO_NODE, ("trv_passes", "bt_passes")),
    "single": Arch(1, "tni_step_single", STATE_SINGLE, layout.CLASSIC_NODE,
                   ("trv_passes", "bt_passes", "lchd_passes", "rchd_passes", "post_passes")),
    "paper": Arch(2, "tni_step_paper", STATE_PAPER, layout.CLASSIC_NODE,
                  ("trv_passes", "bt_passes", "lchd_passes", "rchd_passes", "post_passes")),
}
# single-pipeline pass states (S1 st)
ST1 = {"TRV": 0, "LCHD": 1, "RCHD": 2, "POST": 3}

# counters of the unit (32 bits each), in the order of tni_top's counters port.
# Each TRV keeps a vector with the same indices (its own entries; the others 0).
COUNTERS = (
    ("trv_passes", "TRV-state passes (two-AABB: every pass)"),
    ("bt_passes", "backtrack passes (single pipelines: backtrack POSTs)"),
    ("pushes", ""),
    ("pops", "pops that found an entry"),
    ("stack_drops", "pushes that dropped the oldest entry"),
    ("ist_jobs", "IST jobs sent"),
    ("rays_done", "rays finished"),
    ("rays_overflowed", "finished rays whose stack overflowed"),
    ("tri_tests", "ray-triangle tests"),
    ("ist_jobs_taken", "jobs the ISTs took"),
    ("node_l1_hits", ""),
    ("node_l1_misses", ""),
    ("tri_l1_hits", ""),
    ("tri_l1_misses", ""),
    ("lchd_passes", "single pipelines only"),
    ("rchd_passes", "single pipelines only"),
    ("post_passes", "single pipelines only"),
)
COUNTER_NAMES = [c for c, _ in COUNTERS]
# the counters every TRV core keeps, whatever its step module
CORE_COUNTERS = ("pushes", "pops", "stack_drops", "ist_jobs", "rays_done", "rays_overflowed")
COUNTER_INDEX = {c: i for i, c in enumerate(COUNTER_NAMES)}

KINDS = {"TRV": T.K_TRV, "BT": T.K_BT, "IST": T.K_IST, "LCHD": T.K_LCHD, "RCHD": T.K_RCHD,
         "POST": T.K_POST}
ACTIONS = {"PUSH": T.A_PUSH, "POP": T.A_POP, "IST": T.A_IST, "SHD": T.A_SHD, "BT": T.A_BT,
           "DROP": T.A_DROP, "HIT": T.A_HIT}
ROUNDING = {"RNE": fp.RNE, "RTZ": fp.RTZ, "RDN": fp.RDN, "RUP": fp.RUP}

# ------------------------------------------------------------ linear widths

_TERM = re.compile(r"^\s*(?:(\d+)\s*\*\s*)?([A-Za-z_]\w*|\d+)\s*$")


def _parse(expr: str) -> dict[str, int]:
    """'39 + 3 * W' -> {'': 39, 'W': 3}."""
    out: dict[str, int] = {}
    for term in expr.split("+"):
        m = _TERM.match(term)
        if not m:
            raise ValueError(f"bus width {expr!r}: term {term!r} is not k * SYMBOL")
        k, sym = int(m.group(1) or 1), m.group(2)
        if sym.isdigit():
            k, sym = k * int(sym), ""
        out[sym] = out.get(sym, 0) + k
    return out


def _add(a: dict[str, int], b: dict[str, int]) -> dict[str, int]:
    out = dict(a)
    for s, k in b.items():
        out[s] = out.get(s, 0) + k
    return out


def _verilog(lin: dict[str, int]) -> str:
    parts = [f"{k} * {s}" if k != 1 else s for s, k in lin.items() if s and k]
    const = lin.get("", 0)
    if const or not parts:
        parts.insert(0, str(const))
    return " + ".join(parts)


def _order(bus: Bus):
    """(field, offset, width) as linear expressions."""
    off: dict[str, int] = {}
    for f in bus.fields:
        w = _parse(f.width)
        yield f, off, w
        off = _add(off, w)


def _total(bus: Bus) -> dict[str, int]:
    tot: dict[str, int] = {}
    for _, _, w in _order(bus):
        tot = _add(tot, w)
    return tot


_BY_TOTAL = {f"{b.name}_BITS": b for b in BUSES}


def _eval(lin: dict[str, int], env: dict[str, int]) -> int:
    total = 0
    for s, k in lin.items():
        if not s:
            total += k
        elif s in env:
            total += k * env[s]
        elif s in _BY_TOTAL:
            total += k * _eval(_total(_BY_TOTAL[s]), env)
        else:
            raise KeyError(f"bus width needs {s}")
    return total


def field_layout(bus: Bus, **symbols: int) -> dict[str, tuple[int, int]]:
    """Field -> (offset, width) for concrete parameter values, e.g. field_layout(RAY, W=32)."""
    return {f.name: (_eval(o, symbols), _eval(w, symbols)) for f, o, w in _order(bus)}


def bits(bus: Bus, **symbols: int) -> int:
    return sum(w for _, w in field_layout(bus, **symbols).values())


# ------------------------------------------------------------ generation

INCLUDE = Path(__file__).resolve().parent.parent / "rtl" / "include"


def _symbols(bus: Bus) -> set[str]:
    out = set()
    for f in bus.fields:
        for sym in _parse(f.width):
            if sym in _BY_TOTAL:
                out |= _symbols(_BY_TOTAL[sym])
            elif sym:
                out.add(sym)
    return out


def _bus_lines(b: Bus) -> list[str]:
    allowed = set(HEADERS[b.header])
    if not _symbols(b) <= allowed:
        raise ValueError(f"bus {b.name}: uses {sorted(_symbols(b) - allowed)}, which modules "
                         f"including {b.header} do not define")
    lines = [f"// {b.doc}"]
    for f, off, w in _order(b):
        p = f"{b.prefix}_{f.name.upper()}"
        note = f"  // {f.doc}" if f.doc else ""
        lines.append(f"localparam integer {p} = {_verilog(off)};{note}")
        lines.append(f"localparam integer {p}_BITS = {_verilog(w)};")
    lines.append(f"localparam integer {b.name}_BITS = {_verilog(_total(b))};")
    return lines


def _constants() -> list[str]:
    lines = ["// architectures (tni_top ARCH) and single-pipeline pass states (S1 st)"]
    lines += [f"localparam integer ARCH_{k.upper()} = {a.value};" for k, a in ARCHS.items()]
    lines += [f"localparam [1:0] ST1_{k} = 2'd{v};" for k, v in ST1.items()]
    lines.append("// step-trace kinds and action bits (model/traverse.py K_*, A_*)")
    lines += [f"localparam [2:0] K_{k} = 3'd{v};" for k, v in KINDS.items()]
    lines += [f"localparam [7:0] A_{k} = 8'd{v};" for k, v in ACTIONS.items()]
    lines.append("// rounding modes (model/fp.py)")
    lines += [f"localparam [1:0] RM_{k} = 2'd{v};" for k, v in ROUNDING.items()]
    lines.append("// counters (32 bits each): index into tni_top's and every TRV's counters")
    for i, (name, doc) in enumerate(COUNTERS):
        lines.append(f"localparam integer CT_{name.upper()} = {i};" + (f"  // {doc}" if doc else ""))
    lines.append(f"localparam integer N_CNT = {len(COUNTERS)};")
    return lines


def _arch_functions() -> list[str]:
    """Constant functions of ARCH: token state bits, node record bits, counters kept
    (an unknown ARCH gets the first architecture's, so that elaboration reaches the
    arch_ok check and stops there with its name)."""
    first = next(iter(ARCHS.values()))

    def fn(name, width, doc, value, inputs="arch"):
        out = [f"// {doc}", f"function {width} {name};", f"    input integer {inputs};", "    begin",
               f"        {name} = {value(first)};"]
        for k, a in ARCHS.items():
            out.append(f"        if (arch == ARCH_{k.upper()}) {name} = {value(a)};")
        return out + ["    end", "endfunction"]

    def node_bits_fn():
        """arch_node_bits, standing alone (yosys 0.23 cannot evaluate a constant
        function that calls another in a port's width: tni_trv's node port)."""
        def need(a):
            full = f"32 * TNI_{a.node.name.upper()}_WORDS"
            if a.node not in layout.PACKED_RECORDS:
                return full
            out = f"pk == 0 ? {full} : {layout.packed_need(a.node)}"
            if a.node is layout.TWO_NODE:   # its quantized form (qk > 0) is stored packed
                out = f"qk > 0 ? {layout.packed_need(layout.QUANT_NODE)} : {out}"
            return out
        return (["// node record bits, full (pk = 0) or packed (pk = 1) with fw-bit boxes, or "
                 "quantized to", "// qk-bit counts (qk > 0); model/layout.py record_bits()",
                 "function integer arch_node_bits;", "    input integer arch, pk, fw, qk;",
                 "    integer i, need;", "    begin", f"        need = {need(first)};"]
                + [f"        if (arch == ARCH_{k.upper()}) need = {need(a)};" for k, a in ARCHS.items()]
                + layout.verilog_pow2("arch_node_bits", "need", "need", "0", "        ")[:-1]
                + ["    end", "endfunction"])

    def mask(a):
        names = set(CORE_COUNTERS) | set(a.counters)
        return f"{len(COUNTERS)}'b" + "".join("1" if n in names else "0"
                                              for n in reversed(COUNTER_NAMES))
    return (fn("arch_ok", "integer", "1 for a known architecture", lambda a: 1)[:4]
            + ["        arch_ok = 0;"]
            + [f"        if (arch == ARCH_{k.upper()}) arch_ok = 1;" for k in ARCHS]
            + ["    end", "endfunction"]
            + fn("arch_st_w", "integer", "token state bits (the architecture's S<n> bus)",
               lambda a: f"{a.state.name}_BITS")
            + node_bits_fn()
            + fn("arch_counters", "[N_CNT-1:0]", "counters a TRV of the architecture keeps",
                 mask))


def verilog_headers(buses=BUSES) -> dict[str, str]:
    """Generated include name -> text."""
    out = {}
    for name, syms in HEADERS.items():
        lines = [
            "// SPDX-License-Identifier: MIT",
            "// Generated by `python -m model layout` from model/buses.py. Do not edit.",
            "// Include inside a module that defines " + ", ".join(syms) + " ("
            + "; ".join(SYMBOLS[s] for s in syms) + "); no include guard (module scope).",
            "/* verilator lint_off UNUSEDPARAM */",
        ]
        for b in buses:
            if b.header == name:
                lines += _bus_lines(b)
        if name == "tni_bus.vh":
            lines += _constants()
        lines.append("/* verilator lint_on UNUSEDPARAM */")
        if name == "tni_bus.vh":
            # (Verilator sees a function's result variable hide the function in a
            # module that includes this file and instantiates one that does too)
            lines += ["/* verilator lint_off VARHIDDEN */", *_arch_functions()]
            lines += ["// float field of word i of a 64-byte memory record (tni_layout.vh word offsets)",
                      "function [W-1:0] rec_f;", "    input [511:0] d;", "    input integer i;",
                      "    rec_f = d[32 * i +: W];", "endfunction",
                      "/* verilator lint_on VARHIDDEN */"]
        out[name] = "\n".join(lines) + "\n"
    return out


def write_verilog_headers(include: Path = INCLUDE, buses=BUSES) -> list[Path]:
    include.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, text in verilog_headers(buses).items():
        (include / name).write_text(text)
        paths.append(include / name)
    return paths


def stale_headers(include: Path = INCLUDE, buses=BUSES) -> list[str]:
    """Generated includes in `include` that differ from this table (or are missing)."""
    return [name for name, text in verilog_headers(buses).items()
            if not (include / name).exists() or (include / name).read_text() != text]


def reordered(bus: Bus, a: str, b: str, buses=BUSES) -> tuple[Bus, ...]:
    """`buses` with fields a and b of the bus named like `bus` swapped (the
    table-follows test)."""
    bus = next(x for x in buses if x.name == bus.name)
    fields = list(bus.fields)
    i, j = [k for k, f in enumerate(fields) if f.name in (a, b)]
    fields[i], fields[j] = fields[j], fields[i]
    new = Bus(bus.name, bus.prefix, tuple(fields), bus.doc, bus.header)
    return tuple(new if x is bus else x for x in buses)


def markdown_table() -> str:
    out = []
    for b in BUSES:
        out.append(f"### {b.name} (`{b.prefix}_*`, `{b.name}_BITS` = {_verilog(_total(b))})\n\n"
                   f"{b.doc}\n\n| offset | width | field | note |\n|---|---|---|---|")
        for f, off, w in _order(b):
            out.append(f"| {_verilog(off)} | {_verilog(w)} | `{f.name}` | {f.doc} |")
        out.append("")
    out.append("### counters (`CT_*`)\n\n| index | counter | note |\n|---|---|---|")
    out += [f"| {i} | `{n}` | {d} |" for i, (n, d) in enumerate(COUNTERS)]
    return "\n".join(out) + "\n"
