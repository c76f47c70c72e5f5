# SPDX-License-Identifier: MIT
"""The mutation table's bugs still apply: each one's text occurs exactly once in
its module (a mutant whose text has gone would test nothing), and its check
names a test that exists.  `make mutants` runs them (tb/mutants.py)."""
from __future__ import annotations

from pathlib import Path

import pytest

from tb import mutants
from tb.common.sim import rtl_sources

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("name, module, check, how", mutants.all_mutants(), ids=[m[0] for m in mutants.all_mutants()])
def test_mutant_applies(name, module, check, how):
    old = how.old if isinstance(how, mutants.Mutant) else how[1][1]
    assert rtl_sources(module)[0].read_text().count(old) == 1, f"{name}: {old!r} is not in {module} once"
    if not check.startswith("formal:"):
        path, test = check.split("::")
        assert f"def {test.split('[')[0]}(" in (ROOT / path).read_text(), f"{name}: no {check}"
