# SPDX-License-Identifier: MIT
"""LICENSE matches pyproject.toml, and every source file names it in an SPDX line."""
from __future__ import annotations

import subprocess
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SOURCE = (".py", ".v", ".vh", ".vlt", ".sh", ".lib")


def test_license_file_matches_pyproject():
    lic = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["license"]["text"]
    assert lic == "MIT"
    assert (ROOT / "LICENSE").read_text().startswith("MIT License")


def test_every_source_file_has_an_spdx_line():
    files = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True,
                           check=True).stdout.split()
    src = [f for f in files if f.endswith(SOURCE) or Path(f).name in ("Makefile", "run")]
    assert len(src) > 50
    missing = [f for f in src
               if "SPDX-License-Identifier: MIT" not in "".join((ROOT / f).read_text().splitlines(True)[:3])]
    assert not missing, f"no SPDX line in the first three lines: {missing}"
