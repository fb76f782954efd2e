"""The package's layering, pyproject.toml's import-linter contracts, holds: a wrong-way import or
an import cycle fails here (CI runs this suite) as well as in ``nox -s lint``."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_imports_keep_to_the_layers_and_close_no_cycle():
    lint = Path(sys.executable).parent / "lint-imports"  # installed with the test extra
    done = subprocess.run(
        [str(lint), "--no-cache", "--no-logo"], cwd=ROOT, capture_output=True, text=True
    )
    assert done.returncode == 0, done.stdout + done.stderr
    assert " 0 broken" in done.stdout
