# SPDX-License-Identifier: MIT
"""The accuracy sweep's time and area columns (tb/tni/sweep.py): frames of two
configurations through the RTL on a tiny scene, every hit and step checked, and
the ROBUSTNESS scene cases through it (one configuration's; make test-long both); the
parameters each configuration's T&I unit is mapped with; a hierarchical area
report read into the parts' areas."""
from __future__ import annotations

import json
import os
import re

import pytest

from model import accuracy, robustness
from model.fp import Format
from model.geometry import BOX_RNE, WATERTIGHT, Numerics
from tb.tni import sweep

CONFIGS = "fp32,box8/15-q8"


def test_sweep_runs_every_configuration_through_the_rtl(tmp_path, capsys):
    args = ["--scenes", "default", "--res", "12x8", "--configs", CONFIGS, "--no-hard", "--workers", "1",
            "--rtl", "12x8", "--rtl-scenes", "default", "--rtl-kinds", ",".join(accuracy.RTL_KINDS),
            "--out", str(tmp_path)]
    assert accuracy.main(args) == 0
    rep = json.loads((tmp_path / "results.json").read_text())
    frames = {(f["config"], f["kind"]): f for f in rep["rtl"]}
    assert set(frames) == {(c, k) for c in CONFIGS.split(",") for k in accuracy.RTL_KINDS}
    assert all(f["mismatches"] == 0 and f["rays"] > 0 and f["mrps"] > 0 for f in frames.values())
    # the steps frame checks every step of the primary frame's rays, in the same cycles
    for c in CONFIGS.split(","):
        st, pr = frames[c, "steps"], frames[c, "primary"]
        assert st["trace_checked"] and st["trace_records"] > 0 and not pr["trace_checked"]
        assert (st["rays"], st["cycles"]) == (pr["rays"], pr["cycles"]) == (12 * 8, pr["cycles"])
        assert pr["model_s"] > 0 and "model_s" not in st
    # each in the storage that makes its scene smallest; the quantized nodes read fewer bytes
    assert frames["fp32", "primary"]["storage"] == "full"
    assert frames["box8/15-q8", "primary"]["storage"] == "quantized"
    q, f = (sum(frames[c, "primary"]["scene_bytes"].values()) for c in ("box8/15-q8", "fp32"))
    assert q < f
    # the RTL does the model's work on the same rays: the sweep's rows at 12x8
    rows = {r["config"]: r for r in rep["rows"]}
    for c in CONFIGS.split(","):
        assert frames[c, "primary"]["tri_tests_per_ray"] == pytest.approx(rows[c]["work"]["tri_tests_per_ray"])
    table = (tmp_path / "table.md").read_text()
    assert "## Time through the RTL (12x8)" in table and "| fp32 | full | 7 / 30 |" in table
    assert "| box8/15-q8 | quantized |" in table
    assert "default: through the RTL at 12x8" in (tmp_path / "pareto.md").read_text()
    # a rerun takes every frame from the cache
    capsys.readouterr()
    assert accuracy.main(args) == 0
    log = capsys.readouterr().out
    assert "frames through the RTL" not in log and log.count("(cached)") == 2 + 2 * len(accuracy.RTL_KINDS)
    # --cached reports what is kept and runs no frame: a new configuration's are left out
    more = [a if a != CONFIGS else CONFIGS + ",8/15" for a in args] + ["--cached"]
    assert accuracy.main(more) == 0
    assert "3 of 9 frames through the RTL not run yet, left out" in capsys.readouterr().out
    rep = json.loads((tmp_path / "results.json").read_text())
    assert len(rep["rtl"]) == 6 and len(rep["rows"]) == 3


# the ROBUSTNESS cases through the RTL: the quantized configuration in make test
# (its build is the test above's), FP32's too in make test-long
ROBUST_CONFIGS = CONFIGS if os.environ.get("TNI_LONG") == "1" else "box8/15-q8"


def test_robustness_cases_run_through_each_configurations_rtl(tmp_path):
    """--rtl-robust: the ROBUSTNESS scene cases of each configuration through its
    RTL, every hit and step checked: what the RTL's answers show is what the model
    measured (the MT configurations' leaks from the closed sphere, to the ray)."""
    args = ["--scenes", "default", "--res", "12x8", "--configs", ROBUST_CONFIGS, "--workers", "1",
            "--rtl-robust", "--out", str(tmp_path)]
    assert accuracy.main(args) == 0
    rep = json.loads((tmp_path / "results.json").read_text())
    model = {r["config"]: r["cases"] for r in rep["robustness"]}
    runs = {r["config"]: r for r in rep["rtl_robustness"]}
    assert set(runs) == set(ROBUST_CONFIGS.split(","))
    for c, r in runs.items():
        assert r["mismatches"] == 0 and r["runs"] >= len(robustness.SCENE_CASES) and r["rays"] > 10000
        assert set(r["cases"]) == set(robustness.SCENE_CASES)
        assert {k for k, v in r["cases"].items() if not v["right"]} == \
            {k for k in robustness.SCENE_CASES if not model[c][k]["right"]} == {"T1-T2-T8"}
        assert r["cases"]["T1-T2-T8"]["leaks"] == model[c]["T1-T2-T8"]["leaks"]
        assert sum(r["cases"]["T1-T2-T8"]["leaks"].values()) > 0
    assert runs["box8/15-q8"]["storage"] == "quantized"
    table = (tmp_path / "table.md").read_text()
    assert "## ROBUSTNESS.md's scene cases through the RTL" in table
    assert sum(line.endswith("| yes |") for line in table.splitlines()) == len(runs)


@pytest.mark.parametrize("num, params", [
    (Numerics(), {}),
    (Numerics(fmt=Format(8, 15)), {"PACKED": 1}),
    (Numerics(box_fmt=Format(5, 10), tri_test=WATERTIGHT), {"BOX_EXP_W": 5, "BOX_MAN_W": 10, "TRI_TEST": 1,
                                                            "PACKED": 1}),
    (Numerics(box_rounding=BOX_RNE, box_ulps=0), {"DIRECTED": 0, "BOX_ULPS": 0}),
    (Numerics(fmt=Format(8, 17), box_fmt=Format(8, 15), box_quant=8),
     {"BOX_EXP_W": 8, "BOX_MAN_W": 15, "PACKED": 1, "QUANT": 8}),
])
def test_each_configuration_maps_the_unit_its_frames_run(num, params):
    """top_params: the parameters that differ from tni_top's defaults, the storage
    the configuration's frames run in included (full FP32 records gain nothing packed)."""
    fmt, got = sweep.top_params(num, "two")
    assert fmt == (num.fmt.exp_w, num.fmt.man_w) and got == params
    assert ("PACKED" in got) == (sweep.rtl_storage(num, "two") != "full")


def test_inclusive_areas_add_each_module_its_instances():
    stat = """
=== $paramod$ab\\tni_ray_aabb2 ===

   Number of cells:                 2
     AND2_X1                         2

   Chip area for module '$paramod$ab\\tni_ray_aabb2': 10.5

=== $paramod$cd\\tni_trv ===

   Number of cells:                 3
     $paramod$ab\\tni_ray_aabb2      2
     INV_X1                          1

   Chip area for module '$paramod$cd\\tni_trv': 1.0

=== $paramod\\tni_ist\\TAG_W=9 ===

   Number of cells:                 1
     INV_X1                          1

   Chip area for module '$paramod\\tni_ist\\TAG_W=9': 3.0

=== tni_top ===

   Number of cells:                 6
     $paramod$cd\\tni_trv            4
     $paramod\\tni_ist\\TAG_W=9     1
     BUF_X1                          1

   Chip area for module '\\tni_top': 2.0

=== design hierarchy ===

   tni_top                           1
     $paramod$cd\\tni_trv            4

   Chip area for top module '\\tni_top': 90.0
"""
    got = sweep.inclusive_areas(stat)
    assert got == {"tni_ray_aabb2": 10.5, "tni_trv": 1.0 + 2 * 10.5, "tni_ist": 3.0,
                   "tni_top": 2.0 + 4 * 22.0 + 3.0}


def test_no_frame_source_imports_a_module_the_digest_leaves_out():
    """source_digest leaves out the model's modules of NOT_IN_FRAMES: no file a frame
    runs may import one of them (or a frame's figures could change unkeyed)."""
    names = [n.removesuffix(".py") for n in sweep.NOT_IN_FRAMES]
    pat = re.compile(r"^\s*(?:from\s+(?:model\.|\.)(%s)\b|import\s+model\.(%s)\b|from\s+(?:model|\.)\s+import\s+"
                     r"[^\n]*\b(%s)\b)" % (("|".join(names),) * 3), re.M)
    files = sweep.frame_sources()
    assert any(p.name == "render.py" for p in files) and not any(p.name in sweep.NOT_IN_FRAMES for p in files)
    bad = [f"{p.name}: {m.group(0).strip()}" for p in files if p.suffix == ".py"
           for m in pat.finditer(p.read_text())]
    assert not bad
    assert pat.search("    from . import render, robustness\n") and pat.search("from model.reference import X\n")
