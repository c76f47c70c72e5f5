# SPDX-License-Identifier: MIT
"""Memory layouts shared by the golden model and the RTL: the one definition.

Every record is a sequence of little-endian 32-bit words in one flat memory image.
Three storages lay a record out:

* ``full``: every field in its own word (or its bits of a shared word); float
  fields hold a format's bit pattern in the low bits of their word (upper bits
  zero): kind "f" the triangle format's (EXP_W+MAN_W+1 bits), kind "b" the box
  format's (BOX_EXP_W+BOX_MAN_W+1 bits);
* ``packed`` (the records of PACKED_RECORDS): the same fields back to back, LSB
  first, floats first at their format's width, then the integer fields at their
  ``pbits`` (padding dropped); the record takes the least power-of-two number of
  bytes that holds them, so a narrow format fits more records in a 64-byte line.
  A field's packed offset is ``k * fw + m * qk + c`` bits (fw the record's float
  width, qk the width of its quantized counts, kind "q");
* ``quantized``: packed, with the two-BVH node as QUANT_NODE (child boxes as qk-bit
  counts on a grid of the node's own, model/bvh.py QuantNodes).

``write_verilog_header`` turns this table into ``rtl/include/tni_layout.vh`` (and
the packed records' unpacking into ``tni_layout_unpack.vh``); a test checks both
are current, so the RTL and the model cannot drift apart.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

NULL = 0xFFFF_FFFF  # reserved node index: "no node" (the two-BVH root's parent)
STORAGES = ("full", "packed", "quantized")
# packed two-BVH nodes: 16-bit boxes leave 256 - 12 * 16 = 64 bits of a 32-byte node
# for three indices and two leaf counts: 3 * 19 + 2 * 3 = 63; a packed triangle's
# primitive id takes as many bits, so that 9 floats of up to 26 bits (8/17) fit 32 bytes
PACKED_INDEX_BITS = 19
PACKED_COUNT_BITS = 3


@dataclass(frozen=True)
class Field:
    name: str
    word: int      # word offset inside the record
    lsb: int = 0   # first bit inside the word
    width: int = 32
    kind: str = "u"  # "u" unsigned integer, "f" triangle-format float, "b" box-format float,
                     # "q" a quantized count (packed: qk bits)
    doc: str = ""
    pbits: int | None = None   # packed storage: an integer field's bits (None: width; 0: dropped)
    null: bool = False         # packed storage: all ones stands for NULL


@dataclass(frozen=True)
class Record:
    name: str
    words: int
    fields: tuple[Field, ...]
    doc: str

    @property
    def bytes(self) -> int:
        return 4 * self.words

    def field(self, name: str) -> Field:
        for f in self.fields:
            if f.name == name:
                return f
        raise KeyError(name)


def _box(prefix: str, word: int) -> list[Field]:
    names = ["min_x", "min_y", "min_z", "max_x", "max_y", "max_z"]
    return [Field(f"{prefix}_{n}", word + i, kind="b") for i, n in enumerate(names)]


TWO_NODE = Record(
    "two_node", 16,
    tuple(_box("lc", 0) + _box("rc", 6) + [
        Field("lchild", 12, doc="two-BVH node index if inner, else first primitive",
              pbits=PACKED_INDEX_BITS),
        Field("rchild", 13, doc="two-BVH node index if inner, else first primitive",
              pbits=PACKED_INDEX_BITS),
        Field("lprims_num", 14, 0, 16, doc="0 = inner, n > 0 = leaf of n primitives",
              pbits=PACKED_COUNT_BITS),
        Field("rprims_num", 14, 16, 16, doc="0 = inner, n > 0 = leaf of n primitives",
              pbits=PACKED_COUNT_BITS),
        Field("parent", 15, doc="two-BVH index of the node pointing here; NULL at the root",
              pbits=PACKED_INDEX_BITS, null=True),
    ]),
    "two-BVH node (paper Figure 6): both child boxes of one inner node of the BVH",
)

def _qbox(prefix: str, word: int) -> list[Field]:
    names = ["min_x", "min_y", "min_z", "max_x", "max_y", "max_z"]
    return [Field(f"{prefix}_{n}", word + i // 2, 16 * (i % 2), 16, "q") for i, n in enumerate(names)]


QUANT_NODE = Record(
    "quant_node", 16,
    tuple([Field(f"org_{c}", i, kind="b", doc="the node's box min: the frame's origin"
                 if i == 0 else "") for i, c in enumerate("xyz")]
          + [Field(f"exp_{c}", 3, 8 * i, 8, doc="the frame's step 2^e as the box format's biased "
                   "exponent" if i == 0 else "") for i, c in enumerate("xyz")]
          + _qbox("lc", 4) + _qbox("rc", 7)
          + [Field(f.name, f.word - 2, f.lsb, f.width, doc=f.doc, pbits=f.pbits, null=f.null)
             for f in TWO_NODE.fields if f.kind == "u"]
          + [Field("rsvd0", 14, pbits=0), Field("rsvd1", 15, pbits=0)]),
    "two-BVH node with quantized child boxes (storage quantized; model/bvh.py QuantNodes): a "
    "plane is org + count * 2^e, rounded down (min) or up (max) into the box format; stored "
    "packed only, with qk-bit counts (BOX_QUANT)",
)

CLASSIC_NODE = Record(
    "classic_node", 8,
    tuple(_box("box", 0) + [
        Field("child", 6, doc="left child index (odd; right = left + 1) if inner, else first primitive"),
        Field("count", 7, 0, 8, doc="0 = inner, n > 0 = leaf of n primitives"),
        Field("parent", 7, 8, 24, doc="parent node index; all ones at the root"),
    ]),
    "classic BVH node for the single-pipeline baseline; siblings are adjacent, the root "
    "alone at 0 and every left child at an odd index (tni_step_single backtracks on that)",
)

TRIANGLE = Record(
    "triangle", 16,
    tuple([Field(f"v{v}_{c}", 3 * v + i, kind="f") for v in range(3) for i, c in enumerate("xyz")]
          + [Field("prim_id", 9, doc="primitive id in the source mesh", pbits=PACKED_INDEX_BITS)]
          + [Field(f"rsvd{i}", 10 + i, doc="padding: one triangle per 64-byte cache record"
                   if i == 0 else "", pbits=0) for i in range(6)]),
    "triangle: three vertices (both tests use vertices) and the source primitive id, "
    "padded to 64 bytes so that a triangle is one aligned cache record",
)

RAY = Record(
    "ray", 24,
    tuple([Field("id", 0),
           Field("kind", 1, 0, 1, doc="0 = closest hit, 1 = any hit (shadow)"),
           Field("kx", 1, 8, 2, doc="watertight test: axis order (kz = largest |d|)"),
           Field("ky", 1, 10, 2),
           Field("kz", 1, 12, 2)]
          + [Field(f"org_{c}", 2 + i, kind="f") for i, c in enumerate("xyz")]
          + [Field(f"dir_{c}", 5 + i, kind="f") for i, c in enumerate("xyz")]
          + [Field(f"inv_{c}", 8 + i, kind="b", doc="1/dir, RNE, +-inf for +-0")
             for i, c in enumerate("xyz")]
          + [Field("tmin", 11, kind="f"), Field("tmax", 12, kind="f")]
          + [Field(f"shear_{c}", 13 + i, kind="f", doc="watertight: dx/dz, dy/dz, 1/dz")
             for i, c in enumerate("xyz")]
          + [Field(f"borg_min_{c}", 16 + i, kind="b", doc="org rounded up into the box format: "
                   "the origin the min planes subtract" if i == 0 else "") for i, c in enumerate("xyz")]
          + [Field(f"borg_max_{c}", 19 + i, kind="b", doc="org rounded down: the max planes' origin"
                   if i == 0 else "") for i, c in enumerate("xyz")]
          + [Field("btmin", 22, kind="b", doc="tmin rounded down into the box format"),
             Field("btmax", 23, kind="b", doc="tmax rounded up into the box format")]),
    "ray as the host hands it to the T&I unit: the triangle format's fields and the box "
    "format's (the same values when the formats are equal)",
)

HIT = Record(
    "hit", 8,
    (Field("ray_id", 0), Field("hit", 1, 0, 1), Field("prim_id", 2, doc="NULL on a miss"),
     Field("t", 3, kind="f"), Field("u", 4, kind="f"), Field("v", 5, kind="f"),
     Field("rsvd0", 6), Field("rsvd1", 7)),
    "hit record returned by the T&I unit",
)

TRACE = Record(
    "trace", 5,
    (Field("ray", 0, doc="ray id"),
     Field("node", 1, doc="node, or first primitive (IST step)"),
     Field("next", 2, doc="next node, NULL if none"),
     Field("kind", 3, 0, 3, doc="step kind (model/traverse.py K_*)"),
     Field("hits", 3, 8, 8, doc="box-hit bits, or primitive count (IST step)"),
     Field("action", 3, 16, 8, doc="A_* bits"),
     Field("npop", 3, 24, 8, doc="stack entries removed by a pop"),
     Field("cycle", 4, doc="bench cycle of the step (low 32 bits)")),
    "one traversal step as the bench writes it (tb/hdl/tb_tni.v); a record of all ones "
    "marks the start of a run",
)

RECORDS = (TWO_NODE, QUANT_NODE, CLASSIC_NODE, TRIANGLE, RAY, HIT, TRACE)
# the records with a packed form; the classic node keeps its 32 bytes in either
# storage (16-bit boxes and its two words need 160 bits: a 32-byte record still)
PACKED_RECORDS = (TWO_NODE, QUANT_NODE, TRIANGLE)


@dataclass(frozen=True)
class Place:
    """Where a field lies in a packed record: bit k * fw + m * qk + c, fw the
    float width, qk the quantized counts' width."""
    field: Field
    k: int
    m: int
    c: int
    bits: int | None   # an integer field's packed bits; None: a float (fw) or a count (qk)


def packed_places(rec: Record) -> tuple[Place, ...]:
    if rec not in PACKED_RECORDS:
        raise ValueError(f"record {rec.name} has no packed form")
    floats = [f for f in rec.fields if f.kind in "fb"]
    counts = [f for f in rec.fields if f.kind == "q"]
    out = [Place(f, i, 0, 0, None) for i, f in enumerate(floats)]
    out += [Place(f, len(floats), i, 0, None) for i, f in enumerate(counts)]
    c = 0
    for f in rec.fields:
        if f.kind == "u" and f.pbits != 0:
            b = f.width if f.pbits is None else f.pbits
            out.append(Place(f, len(floats), len(counts), c, b))
            c += b
    return tuple(out)


def packed_extent(rec: Record) -> tuple[int, int, int]:
    """(float fields, count fields, integer bits) of the packed record: it needs
    floats * fw + counts * qk + bits."""
    pl = packed_places(rec)
    return (sum(p.field.kind in "fb" for p in pl), sum(p.field.kind == "q" for p in pl),
            sum(p.bits or 0 for p in pl))


def node_record(storage: str) -> Record:
    """The two-BVH node's record in a storage."""
    return QUANT_NODE if check_storage(storage) == "quantized" else TWO_NODE


def check_storage(storage: str) -> str:
    if storage not in STORAGES:
        raise ValueError(f"storage {storage!r}: expected one of {', '.join(STORAGES)}")
    return storage


def _stored_packed(rec: Record, storage: str) -> bool:
    return check_storage(storage) != "full" and rec in PACKED_RECORDS


def record_bits(rec: Record, storage: str, fw: int, qk: int = 0) -> int:
    """Bits of a record in a storage, fw its float fields' width (qk its counts'):
    the full record's 32 * words, or packed (and quantized) the least power of two
    that holds the fields."""
    if not _stored_packed(rec, storage):
        return 32 * rec.words
    floats, counts, fixed = packed_extent(rec)
    bits = 8
    while bits < floats * fw + counts * qk + fixed:
        bits *= 2
    return bits


def record_bytes(rec: Record, storage: str, fw: int, qk: int = 0) -> int:
    return record_bits(rec, storage, fw, qk) // 8


def placement(rec: Record, name: str, storage: str, fw: int, qk: int = 0) -> tuple[int, int] | None:
    """(first bit, bits) of a field in a storage; None where packed drops it."""
    f = rec.field(name)
    if not _stored_packed(rec, storage):
        return 32 * f.word + f.lsb, f.width
    for p in packed_places(rec):
        if p.field is f:
            width = fw if f.kind in "fb" else qk if f.kind == "q" else p.bits
            return p.k * fw + p.m * qk + p.c, width
    return None
# the bench's binary output streams (hits, step traces) begin every run with one
# record whose words are all MARK, so that a reset mid-frame starts a new stream
MARK = 0xFFFF_FFFF
REGION_ALIGN = 64  # bytes; every region of the memory image starts on this boundary
# bytes before classic node 0 in its region: the root sits alone in the second half
# of the first line and every sibling pair (2k + 1, 2k + 2) then shares one 64-byte
# line, so the single pipeline's LCHD and RCHD fetches of a node hit the same line
CLASSIC_OFFSET = 32

HEADER_PATH = Path(__file__).resolve().parent.parent / "rtl" / "include" / "tni_layout.vh"


def verilog_header() -> str:
    lines = [
        "// SPDX-License-Identifier: MIT",
        "// Generated by `python -m model layout` from model/layout.py. Do not edit.",
        "// Word offsets (32-bit words) and bit fields of every memory record.",
        "// Include inside a module: localparams are module scoped, so no include guard.",
        "/* verilator lint_off UNUSEDPARAM */",
        f"localparam [31:0] TNI_NULL = 32'h{NULL:08x};",
        f"localparam integer TNI_REGION_ALIGN = {REGION_ALIGN};",
        f"localparam [31:0] TNI_MARK = 32'h{MARK:08x};",
    ]
    for r in RECORDS:
        up = r.name.upper()
        lines.append(f"// {r.doc}")
        lines.append(f"localparam integer TNI_{up}_WORDS = {r.words};")
        for f in r.fields:
            fu = f.name.upper()
            lines.append(f"localparam integer TNI_{up}_{fu}_W = {f.word};"
                         + (f"  // {f.doc}" if f.doc else ""))
            if f.width != 32:
                lines.append(f"localparam integer TNI_{up}_{fu}_LSB = {f.lsb};")
                lines.append(f"localparam integer TNI_{up}_{fu}_BITS = {f.width};")
    lines.append("/* verilator lint_on UNUSEDPARAM */")
    # (a module including this file may instantiate one that does too); each function
    # stands alone: yosys 0.23 cannot evaluate a constant function that calls another
    # in a port's width
    lines.append("/* verilator lint_off VARHIDDEN */")
    for r in PACKED_RECORDS:
        fn = f"tni_{r.name}_bits"
        qk = ", qk" if packed_extent(r)[1] else ""
        lines += [f"// bits of a {r.name} as stored: full (pk = 0) or packed (pk = 1, fw-bit floats"
                  + (", qk-bit counts" if qk else "") + "); model/layout.py record_bits()",
                  f"function integer {fn};", f"    input integer pk, fw{qk};", "    integer i;", "    begin",
                  *verilog_pow2(fn, packed_need(r), f"32 * TNI_{r.name.upper()}_WORDS", "pk == 0", "        "),
                  "    end", "endfunction"]
    lines.append("/* verilator lint_on VARHIDDEN */")
    return "\n".join(lines) + "\n"


def packed_need(rec: Record, fw: str = "fw", qk: str = "qk") -> str:
    """The packed record's bits before rounding to a power of two, as a Verilog
    expression of the float and count widths."""
    floats, counts, fixed = packed_extent(rec)
    return f"{floats} * {fw}" + (f" + {counts} * {qk}" if counts else "") + f" + {fixed}"


def verilog_pow2(var: str, need: str, full: str, is_full: str, indent: str) -> list[str]:
    """Statements setting ``var`` to the least power of two (>= 8) at or above
    ``need``, or to ``full`` where ``is_full`` (loop variable i)."""
    return [f"{indent}{var} = 8;", f"{indent}for (i = 0; i < 16; i = i + 1)",
            f"{indent}    if ({var} < {need}) {var} = 2 * {var};",
            f"{indent}if ({is_full}) {var} = {full};"]


UNPACK_PATH = HEADER_PATH.parent / "tni_layout_unpack.vh"


def verilog_unpack_header() -> str:
    """Functions from a packed record to the full one (rtl/mem/tni_unpack.v)."""
    lines = [
        "// SPDX-License-Identifier: MIT",
        "// Generated by `python -m model layout` from model/layout.py. Do not edit.",
        "// A packed record (its bits LSB first, zero above) -> the full record.  Include",
        "// inside a module that defines W, the record's float width, and QK, its counts'",
        "// width (quantized nodes), after tni_layout.vh.",
    ]
    for r in PACKED_RECORDS:
        fn = f"tni_unpack_{r.name}"
        up = r.name.upper()
        lines += [f"function [32 * TNI_{up}_WORDS - 1:0] {fn};",
                  "    /* verilator lint_off UNUSEDSIGNAL */   // the bits above the fields are 0",
                  f"    input [32 * TNI_{up}_WORDS - 1:0] p;",
                  "    /* verilator lint_on UNUSEDSIGNAL */", "    begin",
                  f"        {fn} = {{(32 * TNI_{up}_WORDS){{1'b0}}}};"]
        for p in packed_places(r):
            f = p.field
            dst = f"{fn}[32 * TNI_{up}_{f.name.upper()}_W"
            width = "W" if f.kind in "fb" else "QK" if f.kind == "q" else str(p.bits)
            src = f"p[{p.k} * W + " + (f"{p.m} * QK + " if p.m else "") + f"{p.c} +: {width}]"
            if f.kind in "fbq":
                lsb = f" + TNI_{up}_{f.name.upper()}_LSB" if f.width != 32 else ""
                lines.append(f"        {dst}{lsb} +: {width}] = {src};")
            elif f.null:
                if f.width != 32 or f.lsb:
                    raise ValueError(f"{r.name}.{f.name}: a NULL field must be a whole word")
                lines.append(f"        {dst} +: 32] = &{src} ? TNI_NULL : "
                             f"{{{{(32 - {p.bits}){{1'b0}}}}, {src}}};")
            else:
                lsb = f" + TNI_{up}_{f.name.upper()}_LSB" if f.width != 32 else ""
                lines.append(f"        {dst}{lsb} +: {p.bits}] = {src};")
        lines += ["    end", "endfunction"]
    return "\n".join(lines) + "\n"


def write_verilog_header(path: Path = HEADER_PATH) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(verilog_header())
    (path.parent / UNPACK_PATH.name).write_text(verilog_unpack_header())
    return path


DOC_PATH = Path(__file__).resolve().parent.parent / "docs" / "layout.md"


def markdown_doc() -> str:
    from . import buses   # buses needs this module's records
    return ("# Memory layouts\n\nGenerated by `make layout` from `model/layout.py` (the one "
            "definition; the RTL includes `rtl/include/tni_layout.vh`, generated from the same "
            "table). Words are 32-bit little-endian; float fields hold a format's bit pattern in "
            "their low bits: kind `f` the triangle format's (EXP_W+MAN_W+1 bits), kind `b` the box "
            "format's (BOX_EXP_W+BOX_MAN_W+1 bits). Regions of the memory image (two-BVH "
            f"nodes, classic nodes, triangles) start on {REGION_ALIGN}-byte boundaries; classic "
            f"node 0 lies {CLASSIC_OFFSET} bytes into its region, so that every pair of "
            "siblings (2k + 1, 2k + 2) shares a 64-byte line. "
            f"`NULL` = 0x{NULL:08x}; the classic node's 24-bit parent field uses all ones. "
            "The bench writes its hits and step traces as binary `hit` and `trace` records "
            f"(little-endian words); each run's stream begins with one record of `MARK` = 0x{MARK:08x} "
            "words.\n\n"
            + markdown_table() + packed_markdown()
            + "\n## Internal buses\n\nGenerated from `model/buses.py` into `rtl/include/tni_bus*.vh`: "
            "fields LSB first, offsets and widths in the RTL's parameters (W float bits, SW slot bits, "
            "ST_W step-state bits, TAG_W job-tag bits).\n\n" + buses.markdown_table())


def write_docs(path: Path = DOC_PATH) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(markdown_doc())
    return path


def packed_markdown() -> str:
    out = ["## Packed storage\n",
           "`STORAGE=packed` (tni_top `PACKED`) lays the records below out with their fields back "
           "to back, LSB first: the floats at their format's width fw, then the integer fields at "
           "the widths given (padding dropped). A record takes the least power-of-two number of "
           "bytes that holds it, so that records never straddle a 64-byte line; "
           "`rtl/mem/tni_unpack.v` turns one back into the full layout "
           f"(`rtl/include/tni_layout_unpack.vh`, generated). Packed indices are "
           f"{PACKED_INDEX_BITS} bits (a scene of at most {(1 << PACKED_INDEX_BITS) - 2:,} nodes "
           f"and triangles; all ones is NULL) and leaf counts {PACKED_COUNT_BITS} bits (leaves of "
           f"at most {(1 << PACKED_COUNT_BITS) - 1}). The classic node keeps its full layout.\n"]
    for r in PACKED_RECORDS:
        qk = 8 if r is QUANT_NODE else 0
        sizes = ", ".join(f"{record_bytes(r, 'packed', fw, qk)} B at fw = {fw}" for fw in (32, 24, 16)) \
            + (" with qk = 8" if qk else "")
        out.append(f"### {r.name}, packed ({sizes})\n\n| first bit | bits | field |\n|---|---|---|")
        for p in packed_places(r):
            first = " + ".join([f"{p.k} fw"] * bool(p.k) + [f"{p.m} qk"] * bool(p.m)
                               + [str(p.c)] * bool(p.c)) or "0"
            width = "fw" if p.field.kind in "fb" else "qk" if p.field.kind == "q" else p.bits
            out.append(f"| {first} | {width} | `{p.field.name}` |")
        out.append("")
    return "\n".join(out)


def markdown_table() -> str:
    out = []
    for r in RECORDS:
        out.append(f"### {r.name} ({r.bytes} bytes)\n\n{r.doc}\n\n| word | bits | field | kind | note |\n|---|---|---|---|---|")
        for f in r.fields:
            bits = f"{f.lsb + f.width - 1}:{f.lsb}"
            out.append(f"| {f.word} | {bits} | `{f.name}` | {f.kind} | {f.doc} |")
        out.append("")
    return "\n".join(out)
