# SPDX-License-Identifier: MIT
"""The mutation table's bugs still apply: each one's text occurs exactly once in
its module (a mutant whose text has gone would test nothing), and its check
names a test that exists.  `make mutants` runs them (tb/mutants.py)."""
from __future__ import annotations

import subprocess
import sys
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


def test_every_check_is_a_collected_test():
    """A simulation mutant's check names a test pytest collects (a stale id would
    make `make mutants` stop on it)."""
    checks = sorted({m.check for m in mutants.SIM_MUTANTS})
    r = subprocess.run([sys.executable, "-m", "pytest", "--collect-only", "-q", "-p", "no:cacheprovider",
                        *{c.split("::")[0] for c in checks}], cwd=ROOT, capture_output=True, text=True)
    ids = set(r.stdout.split())
    missing = [c for c in checks if c not in ids]
    assert not missing, f"checks pytest does not collect: {missing}"
