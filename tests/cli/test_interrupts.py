"""SIGINT and SIGTERM in the middle of a mission: exit 130 / 143 with a one-line message, and
the folder holds no temporary file and no half-written output (each either absent or whole).

The mission runs in a subprocess (signals go to a process, not to a test); every wait is
bounded and the subprocess is killed at the end whatever happened.
"""

from __future__ import annotations

import json
import os
import selectors
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from morphomove.cli import EXIT_SIGINT, EXIT_SIGTERM

MISSION = (
    "import sys; from morphomove.cli import main; "
    "sys.exit(main(['mission', '--sim', 'twin', '--json', {j!r}, '--plot', {p!r}{video}]))"
)
START_TIMEOUT_S = 240.0
"""Longest wait for the mission's first ``walk_start`` line (imports, planning, MPC setup)."""

IN_WALK_S = 0.2
"""How long after ``walk_start`` the signal is sent: inside the walk's MPC solves (CasADi
swallows an interrupt there; the command must still end), well before the mission's end."""

EXIT_TIMEOUT_S = 60.0
"""Longest wait for the command to end after the signal."""


def _video_problem() -> str | None:
    """Why ``--video`` cannot run here, or ``None``: the encoder and an OpenGL backend."""
    try:
        import imageio_ffmpeg

        imageio_ffmpeg.get_ffmpeg_exe()
    except (ImportError, RuntimeError) as exc:
        return f"no mp4 encoder (imageio-ffmpeg): {exc}"
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL") or "egl"}
    probe = subprocess.run(
        [sys.executable, "-c", "from morphomove.cli.mission import _Video; _Video('probe.mp4')"],
        capture_output=True,
        text=True,
        env=env,
        cwd=os.environ.get("TMPDIR", "/tmp"),
        timeout=120,
        check=False,
    )
    if probe.returncode != 0:
        return f"no OpenGL backend for MuJoCo's renderer: {probe.stderr.strip()[-300:]}"
    return None


def _default_sigint() -> None:
    """In the child before it starts: SIGINT to its default, so that Python installs its
    handler. A test run started in the background of a shell without job control inherits
    SIGINT ignored, and an ignored SIGINT stays ignored (the command line keeps it so)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _wait_for_line(proc: subprocess.Popen[str], needle: str, timeout_s: float) -> list[str]:
    """Read ``proc``'s stderr until a line holds ``needle``; the lines read. Fails on timeout
    or when the process ends first."""
    assert proc.stderr is not None
    lines: list[str] = []
    deadline = time.monotonic() + timeout_s
    with selectors.DefaultSelector() as sel:
        sel.register(proc.stderr, selectors.EVENT_READ)
        while time.monotonic() < deadline:
            if not sel.select(timeout=max(0.0, deadline - time.monotonic())):
                continue
            line = proc.stderr.readline()
            if not line:  # end of file: the process ended
                break
            lines.append(line)
            if needle in line:
                return lines
    pytest.fail(f"no {needle!r} line within {timeout_s} s; stderr:\n{''.join(lines)[-3000:]}")


def _signal_when(
    argv: list[str],
    needle: str,
    sig: signal.Signals,
    delay_s: float = 0.0,
    cwd: Path | None = None,
    env: dict[str, str] | None = None,
) -> tuple[int, str]:
    """Run ``argv``, send ``sig`` ``delay_s`` after the first stderr line holding ``needle``;
    its exit code and the rest of its stderr. The process is killed at the end whatever
    happened."""
    proc = subprocess.Popen(
        argv,
        cwd=cwd,
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=_default_sigint,
    )
    try:
        _wait_for_line(proc, needle, START_TIMEOUT_S)
        time.sleep(delay_s)
        proc.send_signal(sig)
        rest = proc.communicate(timeout=EXIT_TIMEOUT_S)[1]
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(timeout=30)
    return proc.returncode, rest


def _assert_clean(folder: Path, outputs: dict[str, Path]) -> None:
    """No hidden (temporary) file, and every output absent or whole."""
    hidden = [p.name for p in folder.iterdir() if p.name.startswith(".")]
    assert not hidden, f"temporary files left: {hidden}"
    if outputs["json"].exists():
        assert json.loads(outputs["json"].read_text())["status"]
    if outputs["plot"].exists():
        assert outputs["plot"].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    video = outputs.get("video")
    if video is not None and video.exists():
        assert video.read_bytes()[4:8] == b"ftyp"


@pytest.mark.slow
@pytest.mark.parametrize(
    ("sig", "code", "name"),
    [(signal.SIGINT, EXIT_SIGINT, "SIGINT"), (signal.SIGTERM, EXIT_SIGTERM, "SIGTERM")],
)
@pytest.mark.parametrize("with_video", [True, False], ids=["video", "no-video"])
def test_an_interrupted_mission_cleans_up(
    tmp_path: Path, sig: signal.Signals, code: int, name: str, with_video: bool
) -> None:
    if with_video:
        problem = _video_problem()
        if problem is not None:
            pytest.skip(f"--video cannot run here ({problem}); the interrupt is tested without")
    outputs = {"json": tmp_path / "m.json", "plot": tmp_path / "m.png"}
    video = ""
    if with_video:
        outputs["video"] = tmp_path / "m.mp4"
        video = f", '--video', {str(outputs['video'])!r}"
    script = MISSION.format(j=str(outputs["json"]), p=str(outputs["plot"]), video=video)
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL") or "egl"}
    returncode, rest = _signal_when(
        [sys.executable, "-c", script], "walk_start", sig, IN_WALK_S, cwd=tmp_path, env=env
    )
    assert returncode == code, rest[-3000:]
    assert f"morphomove mission: interrupted ({name})" in rest.splitlines()[-1]
    assert "Traceback" not in rest
    _assert_clean(tmp_path, outputs)


PARALLEL_SWEEP = (
    "kind: walk\ncontrollers: [open-loop]\nseeds: 60\n"
    "grid:\n  simulator.disturbance: [default, rough]\n"
)
"""120 short kinematic walks: a few seconds on two workers, so that a signal sent after the
first results lands in the middle of the batch."""


def _processes_naming(text: str) -> list[int]:
    """The processes whose command line holds ``text`` (a forked worker keeps its parent's)."""
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            cmdline = (entry / "cmdline").read_bytes().decode(errors="replace")
        except OSError:  # ended meanwhile
            continue
        if text in cmdline:
            found.append(int(entry.name))
    return found


@pytest.mark.slow
@pytest.mark.skipif(not Path("/proc/self/cmdline").exists(), reason="needs Linux's /proc")
@pytest.mark.parametrize(
    ("sig", "code", "name"),
    [(signal.SIGINT, EXIT_SIGINT, "SIGINT"), (signal.SIGTERM, EXIT_SIGTERM, "SIGTERM")],
)
def test_an_interrupted_parallel_sweep_keeps_whole_results_ends_its_workers_and_resumes(
    tmp_path: Path, sig: signal.Signals, code: int, name: str
) -> None:
    spec, out = tmp_path / "sweep.yaml", tmp_path / "out"
    spec.write_text(PARALLEL_SWEEP)
    argv = [sys.executable, "-m", "morphomove", "sweep", str(spec), "--out", str(out)]
    returncode, rest = _signal_when([*argv, "--jobs", "2"], "[10/120", sig)
    assert returncode == code, rest[-3000:]
    assert rest.splitlines()[-1] == f"morphomove sweep: interrupted ({name})"
    assert "Traceback" not in rest
    assert _processes_naming(str(out)) == []  # no worker outlives the command
    # no temporary file; the lock file stays, unlocked (batch/out_folder.py: a killed run
    # leaves nothing to clean up, and a second run must lock the same file)
    assert [p.name for p in out.iterdir() if p.name.startswith(".")] == [".morphomove.lock"]
    resumed = subprocess.run(
        [*argv, "--jobs", "1"], capture_output=True, text=True, timeout=START_TIMEOUT_S
    )
    assert resumed.returncode == 0, resumed.stderr[-3000:]
    done = int(resumed.stderr.split("resuming: ", 1)[1].split(" of ", 1)[0])
    assert 10 <= done < 120  # the results written before the signal were kept, not all ran
    assert f"({done} resumed, {120 - done} run)" in resumed.stdout
