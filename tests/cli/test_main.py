import contextlib
import signal

import pytest

from morphomove.cli import EXIT_SIGINT, EXIT_SIGTERM, main


def test_scenarios_lists_builtins(capsys):
    assert main(["scenarios"]) == 0
    out = capsys.readouterr().out
    assert "paper-barrier" in out


@pytest.mark.parametrize(
    ("sig", "code", "name"),
    [(signal.SIGINT, EXIT_SIGINT, "SIGINT"), (signal.SIGTERM, EXIT_SIGTERM, "SIGTERM")],
)
def test_a_signal_ends_the_command_with_its_exit_code(monkeypatch, capsys, sig, code, name):
    import morphomove.cli.scenarios as scenarios

    cleaned = []

    def interrupted(args):
        try:
            signal.raise_signal(sig)
        finally:
            cleaned.append(True)  # the way out runs every cleanup
        raise AssertionError("the signal did not end the command")

    before = signal.getsignal(signal.SIGTERM)
    monkeypatch.setattr(scenarios, "run", interrupted)
    assert main(["scenarios"]) == code
    assert cleaned == [True]
    assert capsys.readouterr().err == f"morphomove scenarios: interrupted ({name})\n"
    assert signal.getsignal(signal.SIGTERM) is before  # the previous handler is back


def test_signal_exit_codes_are_the_shells():
    assert (EXIT_SIGINT, EXIT_SIGTERM) == (130, 143)  # 128 + the signal's number


@pytest.mark.parametrize(("sig", "code"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_swallowed_on_the_way_still_ends_the_command(monkeypatch, capsys, sig, code):
    """As CasADi's solvers do: they catch the interrupt of a solve and return."""
    import morphomove.cli.scenarios as scenarios
    from morphomove.cli import Terminated, raise_if_interrupted

    reached = []

    def swallowing(args):
        with contextlib.suppress(KeyboardInterrupt, Terminated):  # swallowed
            signal.raise_signal(sig)
        reached.append("after the solve")
        raise_if_interrupted()  # the command's next safe point
        reached.append("too far")
        return 0

    monkeypatch.setattr(scenarios, "run", swallowing)
    assert main(["scenarios"]) == code
    assert reached == ["after the solve"]
    assert "interrupted" in capsys.readouterr().err

    def swallowing_to_the_end(args):
        with contextlib.suppress(KeyboardInterrupt, Terminated):
            signal.raise_signal(sig)
        return 0

    monkeypatch.setattr(scenarios, "run", swallowing_to_the_end)
    assert main(["scenarios"]) == code  # never raised again: still reported as interrupted
    monkeypatch.undo()
    assert main(["scenarios"]) == 0  # a fresh run starts with no signal recorded


def test_the_console_script_freezes_the_heap_before_exit_and_a_caller_s_main_does_not(
    monkeypatch, capsys
):
    """The console script's process skips the last collections at exit (``gc.freeze``); a
    Python caller of ``main(argv)`` keeps its collector as it was."""
    import gc
    import sys

    frozen: list[bool] = []
    monkeypatch.setattr(gc, "freeze", lambda: frozen.append(True))
    assert main(["scenarios"]) == 0 and frozen == []
    monkeypatch.setattr(sys, "argv", ["morphomove", "scenarios"])
    assert main() == 0 and frozen == [True]
    assert "paper-barrier" in capsys.readouterr().out


def test_a_command_s_parser_imports_only_its_own_module():
    """``morphomove sweep ...`` builds the sweep parser alone; the top level's help and an
    unknown command still see every command."""
    import subprocess
    import sys

    code = (
        "import sys\n"
        "from morphomove.cli import build_parser\n"
        "build_parser('export-model').parse_args(['export-model', '--help'])\n"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert run.returncode == 0 and "--urdf" in run.stdout
    code = (
        "import sys\n"
        "from morphomove.cli import build_parser\n"
        "build_parser('sweep')\n"
        "print(sorted(m for m in sys.modules if m.startswith('morphomove.cli.')))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True).stdout
    # the shared options modules are the package's own; no other command's module is imported
    shared = "'morphomove.cli.counts', 'morphomove.cli.options', 'morphomove.cli.output_paths'"
    assert out.strip() == f"[{shared}, 'morphomove.cli.sweep']"
    from morphomove.cli import build_parser

    full = build_parser("no-such-command").format_help()
    assert all(name in full for name in ("scenarios", "sweep", "export-model"))
