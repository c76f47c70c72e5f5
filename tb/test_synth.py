# SPDX-License-Identifier: MIT
"""The yosys flow of synth/synth.py on a whole unit: register arrays counted as
storage bits (exactly what the RTL declares), the rest mapped as logic."""
from __future__ import annotations

import shutil
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "synth"))
import synth  # noqa: E402

DUMP = r"""module \top
  cell \mid \a
  cell \mid \b
  cell $mem_v2 \m0
    parameter \SIZE 4
    parameter \WIDTH 3
end
module \mid
  cell \leaf \x
end
module \leaf
  cell $mem_v2 \m
    parameter \SIZE 8
    parameter \WIDTH 5
end
"""


def test_memory_bits_counts_every_instance():
    # top: 4x3; two mids, each one leaf of 8x5
    assert synth.memory_bits(DUMP, "top") == 12 + 2 * 40


def trv1_storage_bits(exp_w: int, man_w: int, slots: int, depth: int) -> int:
    """Bits of the single-pipeline TRV's register arrays (tni_trv and
    tni_step_single), from their declarations."""
    w = exp_w + man_w + 1
    sw = max(1, (slots - 1).bit_length())
    pw = depth.bit_length()
    slot = (32 + 1 + 1 + 6 + 4 * 3 * w + 2 * w + 1 + 32 + 3 * w   # ray, hit record
            + 32 * depth + w * depth + pw + 1                       # short stack
            + 1 + 32 + 32 + 1 + 1 + 2 * w                           # first, child, parent, hits
            + 32 + 2 + 1 + 32 + 1 + 32 + 17)                        # continuation, job
    tok = sw + 32 + 2 + 1 + 32
    res = 33 + 3 * w + sw
    job = 11 * w + 57 + sw
    hit = 65 + 3 * w
    return slots * slot + slots * (tok + res + job) + 4 * hit


@pytest.mark.skipif(not shutil.which("yosys"), reason="yosys not available")
def test_whole_trv_storage_and_logic():
    r = synth.synth_one("tni_trv_single", (5, 10), 1, False)
    assert r["storage_bits"] == trv1_storage_bits(5, 10, 128, 8)
    assert r["logic_nand2"] > 10000 and r["flip_flops"] > 0
