"""Protocol modules, ``import morphomove`` and ``morphomove list`` load no heavy dependency.

Each check runs in a fresh interpreter (the test process itself has loaded everything), either
asking ``sys.modules`` after the import or reading what ``python -X importtime`` reports.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

HEAVY = ("casadi", "numba", "mujoco", "ompl", "matplotlib", "rosbags")
"""Dependencies only an implementation may load."""

SRC = Path(__file__).resolve().parents[1] / "src"


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(SRC), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    return env


def _loaded_after_import(module: str) -> list[str]:
    code = (
        f"import json, sys, {module}; print(json.dumps([m for m in {HEAVY!r} if m in sys.modules]))"
    )
    run = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=_env(), check=True
    )
    return json.loads(run.stdout.strip().splitlines()[-1])


def _imported_by(argv: list[str]) -> tuple[set[str], subprocess.CompletedProcess[str]]:
    """The top-level packages ``python -X importtime ARGV`` imports, and the run."""
    run = subprocess.run(
        [sys.executable, "-X", "importtime", *argv], capture_output=True, text=True, env=_env()
    )
    names = {
        line.rsplit("|", 1)[-1].strip().split(".")[0]
        for line in run.stderr.splitlines()
        if line.startswith("import time:") and "|" in line
    }
    return names, run


@pytest.mark.parametrize(
    "module",
    [
        "morphomove",
        "morphomove.roles",
        "morphomove.control.base",
        "morphomove.sim.registry",
        "morphomove.sim.sensors",
        "morphomove.control.estimation",
        "morphomove.world.scenario",
        "morphomove.cli",
    ],
)
def test_protocol_modules_import_no_implementation(module):
    assert _loaded_after_import(module) == []


@pytest.mark.parametrize(
    "argv", [["-m", "morphomove", "list"], ["-m", "morphomove", "list", "--json"]]
)
def test_morphomove_list_imports_no_implementation(argv):
    names, run = _imported_by(argv)
    assert run.returncode == 0, run.stderr[-2000:]
    assert "morphomove" in names  # importtime did report the imports
    assert sorted(names & set(HEAVY)) == []


def test_importtime_sees_a_heavy_import():
    # the check above would pass vacuously if importtime reported nothing of the kind
    names, run = _imported_by(["-c", "import casadi"])
    assert run.returncode == 0
    assert "casadi" in names
