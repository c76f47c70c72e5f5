# SPDX-License-Identifier: MIT
"""Memory layouts shared by the golden model and the RTL: the one definition.

Every record is a sequence of little-endian 32-bit words in one flat memory image.
Float fields hold a format's bit pattern in the low bits of their word (upper bits
zero): kind "f" the triangle format's (EXP_W+MAN_W+1 bits), kind "b" the box
format's (BOX_EXP_W+BOX_MAN_W+1 bits).  ``write_verilog_header`` turns this table into
``rtl/include/tni_layout.vh``; a test checks that file is current, so the RTL and
the model cannot drift apart.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

NULL = 0xFFFF_FFFF  # reserved node index: "no node" (the two-BVH root's parent)


@dataclass(frozen=True)
class Field:
    name: str
    word: int      # word offset inside the record
    lsb: int = 0   # first bit inside the word
    width: int = 32
    kind: str = "u"  # "u" unsigned integer, "f" triangle-format float, "b" box-format float
    doc: str = ""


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
        Field("lchild", 12, doc="two-BVH node index if inner, else first primitive"),
        Field("rchild", 13, doc="two-BVH node index if inner, else first primitive"),
        Field("lprims_num", 14, 0, 16, doc="0 = inner, n > 0 = leaf of n primitives"),
        Field("rprims_num", 14, 16, 16, doc="0 = inner, n > 0 = leaf of n primitives"),
        Field("parent", 15, doc="two-BVH index of the node pointing here; NULL at the root"),
    ]),
    "two-BVH node (paper Figure 6): both child boxes of one inner node of the BVH",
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
          + [Field("prim_id", 9, doc="primitive id in the source mesh")]
          + [Field(f"rsvd{i}", 10 + i, doc="padding: one triangle per 64-byte cache record"
                   if i == 0 else "") for i in range(6)]),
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

RECORDS = (TWO_NODE, CLASSIC_NODE, TRIANGLE, RAY, HIT, TRACE)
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
    return "\n".join(lines) + "\n"


def write_verilog_header(path: Path = HEADER_PATH) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(verilog_header())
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
            + markdown_table()
            + "\n## Internal buses\n\nGenerated from `model/buses.py` into `rtl/include/tni_bus*.vh`: "
            "fields LSB first, offsets and widths in the RTL's parameters (W float bits, SW slot bits, "
            "ST_W step-state bits, TAG_W job-tag bits).\n\n" + buses.markdown_table())


def write_docs(path: Path = DOC_PATH) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(markdown_doc())
    return path


def markdown_table() -> str:
    out = []
    for r in RECORDS:
        out.append(f"### {r.name} ({r.bytes} bytes)\n\n{r.doc}\n\n| word | bits | field | kind | note |\n|---|---|---|---|---|")
        for f in r.fields:
            bits = f"{f.lsb + f.width - 1}:{f.lsb}"
            out.append(f"| {f.word} | {bits} | `{f.name}` | {f.kind} | {f.doc} |")
        out.append("")
    return "\n".join(out)
