"""An OMPL run ends without the bindings' leak report on standard error."""

from __future__ import annotations

import subprocess
import sys


def test_an_ompl_plan_prints_no_nanobind_lines():
    cmd = [sys.executable, "-m", "morphomove", "plan", "paper-barrier", "--flight", "rrt-connect"]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert "fly" in done.stdout
    assert "nanobind" not in done.stderr
