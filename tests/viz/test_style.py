"""The shared figure style: every command's figure is drawn with the palette's fixed colours
(walk / fly alike in the plan, mission and compare figures; MPC / open loop in the experiment
figure), the style's sizes, fonts and title format, and the caller's rcParams stay as they
were."""

from __future__ import annotations

import subprocess
import sys

import matplotlib
import pytest
from matplotlib.colors import to_hex

from morphomove.gait.schedule import build_schedule
from morphomove.gait.trajectory import foot_loop
from morphomove.mission.experiments import run_experiment
from morphomove.mission.options import MissionOptions
from morphomove.mission.runner import run_mission
from morphomove.planning.base import plan as make_plan
from morphomove.robot import DEFAULT_PARAMS
from morphomove.viz.compare_plot import compare_figure
from morphomove.viz.experiment_plot import experiment_figure
from morphomove.viz.gait_plot import LIMB_COLOURS, gait_figure, schedule_figure
from morphomove.viz.mission_plot import mission_figure
from morphomove.viz.plan_plot import plan_figure
from morphomove.viz.style import (
    FONT_SIZE_PT,
    LEGEND_FONT_SIZE_PT,
    PALETTE,
    RC,
    SERIES,
    SUPTITLE_FONT_SIZE_PT,
    TITLE_FONT_SIZE_PT,
    WIDE_IN,
    WIDE_TALL_IN,
    figure_style,
    figure_title,
)
from morphomove.world.scenario import load_scenario, parse_scenario

# a wall across a small world: the plan walks, flies over and walks on
WALL = {
    "world": {
        "size_m": [4.0, 2.0, 2.0],
        "resolution_m": 0.1,
        "obstacles": [{"box": {"min": [1.9, 0.0, 0.0], "max": [2.1, 2.0, 0.6]}}],
    },
    "start": [0.5, 1.0, 0.0],
    "goal": [3.5, 1.0, 0.0],
}

# a user's own settings, far from the style's: a figure must not pick them up
USER_RC = {"font.size": 3.0, "lines.linewidth": 7.0, "xtick.labelsize": 20.0, "axes.grid": False}


def _hex(c) -> str:
    return to_hex(c, keep_alpha=False)


def _colours(ax) -> set[str]:
    return {_hex(ln.get_color()) for ln in ax.get_lines()}


def _check_text(fig, size_in) -> None:
    """The style's size, font sizes and title format on ``fig`` (drawn, so that lazily made
    artists such as tick labels exist)."""
    fig.draw_without_rendering()
    assert tuple(fig.get_size_inches()) == pytest.approx(size_in)
    assert fig._suptitle.get_fontsize() == SUPTITLE_FONT_SIZE_PT
    for ax in fig.axes:
        assert ax.xaxis.label.get_fontsize() == FONT_SIZE_PT
        assert {t.get_fontsize() for t in ax.get_yticklabels()} <= {FONT_SIZE_PT}
        if ax.get_title():
            assert ax.title.get_fontsize() == TITLE_FONT_SIZE_PT
        if ax.get_legend() is not None:
            sizes = {t.get_fontsize() for t in ax.get_legend().get_texts()}
            assert sizes == {LEGEND_FONT_SIZE_PT}


@pytest.fixture(scope="module")
def wall():
    sc = parse_scenario(WALL)
    return sc, run_mission(sc, MissionOptions(plant="kinematic", seed=0))


def test_palette_meanings_are_distinct_and_named_by_result_names():
    hues = [PALETTE.walk, PALETTE.fly, PALETTE.mpc, PALETTE.open_loop, PALETTE.hidden]
    hues += [PALETTE.start, PALETTE.goal, PALETTE.reference]
    assert len(set(hues)) == len(hues)  # no two meanings that share a figure share a colour
    assert PALETTE.of("walk") == PALETTE.walk and PALETTE.of("fly") == PALETTE.fly
    assert PALETTE.of("open-loop") == PALETTE.open_loop and PALETTE.of("mpc") == PALETTE.mpc
    assert PALETTE.of("my-controller") is None
    assert figure_title("plan", "detour") == "plan: detour"
    assert figure_title("plan", "detour", "walk") == "plan: detour\nwalk"


def test_plan_figure_in_the_style():
    sc = load_scenario("paper-barrier")
    with matplotlib.rc_context(USER_RC):
        fig = plan_figure(make_plan(sc, "paper"), sc)
        _check_text(fig, WIDE_TALL_IN)
    top, prof = fig.axes[:2]
    assert _colours(top) == {PALETTE.walk, PALETTE.fly}
    assert _colours(prof) >= {PALETTE.walk, PALETTE.fly}
    assert {_hex(c) for c in top.collections[-1].get_facecolors()} == {PALETTE.goal}
    assert fig.get_suptitle().startswith("plan: paper-barrier\n")
    # the style's grid, not the user's
    assert any(line.get_visible() for line in top.xaxis.get_gridlines())


def test_mission_figure_in_the_style(wall):
    sc, res = wall
    assert res.modes_executed == ["walk", "fly", "walk"]
    with matplotlib.rc_context(USER_RC):
        fig = mission_figure(res, sc)
        _check_text(fig, WIDE_IN)
    top = fig.axes[0]
    by_label = {ln.get_label(): ln for ln in top.get_lines()}
    assert _hex(by_label["executed: walk"].get_color()) == PALETTE.walk
    assert _hex(by_label["executed: fly"].get_color()) == PALETTE.fly
    assert _hex(by_label["planned path"].get_color()) == PALETTE.reference
    assert _hex(by_label["start"].get_color()) == PALETTE.start
    assert _hex(by_label["goal"].get_color()) == PALETTE.goal
    # every drawn segment in its mode's colour, both modes present
    drawn = {_hex(ln.get_color()) for ln in top.get_lines() if len(ln.get_xdata()) > 1}
    assert drawn == {PALETTE.walk, PALETTE.fly, PALETTE.reference}
    assert by_label["planned path"].get_linewidth() != USER_RC["lines.linewidth"]
    assert fig.get_suptitle().startswith("mission: ")


def test_a_failure_marker_in_its_colour():
    from morphomove.mission.sensing import NullObstacleSensor

    sc = parse_scenario(
        {
            "world": {
                "size_m": [8.0, 6.0, 2.0],
                "resolution_m": 0.1,
                "hidden_obstacles": [{"box": {"min": [4.0, 1.0, 0.0], "max": [4.2, 5.0, 1.0]}}],
            },
            "start": [1.0, 3.0, 0.0],
            "goal": [7.0, 3.0, 0.0],
        }
    )
    res = run_mission(sc, MissionOptions(plant="kinematic", obstacle_sensor=NullObstacleSensor()))
    lines = {ln.get_label(): ln for ln in mission_figure(res, sc).axes[0].get_lines()}
    assert _hex(lines["collided"].get_color()) == PALETTE.failure


def test_experiment_figure_in_the_style():
    runs = [run_experiment("straight-line", c, seed=1) for c in ("mpc", "open-loop")]
    with matplotlib.rc_context(USER_RC):
        fig = experiment_figure(runs)
        _check_text(fig, WIDE_IN)
    top, err = fig.axes[:2]
    by_label = {ln.get_label(): _hex(ln.get_color()) for ln in top.get_lines()}
    assert by_label["reference"] == PALETTE.reference
    assert by_label["with MPC (cycle ends)"] == PALETTE.mpc
    assert by_label["without MPC (cycle ends)"] == PALETTE.open_loop
    assert _colours(err) == {PALETTE.mpc, PALETTE.open_loop}
    assert fig.get_suptitle().startswith("experiment: straight-line\n")


def _row(name: str, energy_modes: list[str]) -> dict:
    def res(e: float, t: float, modes: list[str]) -> dict:
        return {"status": "ok", "energy_j": e, "time_s": t, "modes": modes}

    return {
        "name": name,
        "results": {
            "paper": res(100.0, 50.0, ["walk"]),
            "energy": res(90.0, 40.0, energy_modes),
            "time": res(300.0, 5.0, ["walk", "fly", "walk"]),
        },
    }


def test_compare_figure_colours_each_plan_by_its_modes():
    payload = {
        "objectives": ["paper", "energy", "time"],
        "shortcut": True,
        "scenarios": [_row("a", ["walk"]), _row("b", ["walk", "fly", "walk"])],
    }
    with matplotlib.rc_context(USER_RC):
        fig = compare_figure(payload)
        _check_text(fig, WIDE_IN)
    ax = fig.axes[0]
    energy, time = ax.collections[:2]
    assert [_hex(c) for c in energy.get_facecolors()] == [PALETTE.walk, PALETTE.fly]
    assert {_hex(c) for c in time.get_facecolors()} == {PALETTE.fly}
    assert _colours(ax) == {PALETTE.reference}  # the paper's line at 1
    assert fig.get_suptitle().startswith("compare: 2 scenarios\n")


def test_gait_figures_in_the_style():
    loop = foot_loop(0.12, DEFAULT_PARAMS)
    with matplotlib.rc_context(USER_RC):
        fig = gait_figure(loop, DEFAULT_PARAMS)
        _check_text(fig, WIDE_IN)
    by_label = {ln.get_label(): _hex(ln.get_color()) for ln in fig.axes[0].get_lines()}
    assert by_label["stance (z = -H)"] == PALETTE.stance
    assert by_label["swing (Archimedes spiral)"] == PALETTE.swing
    assert fig.get_suptitle().startswith("gait: ")
    with matplotlib.rc_context(USER_RC):
        fig = schedule_figure(build_schedule([0.1, 0.12], 0), DEFAULT_PARAMS)
        _check_text(fig, WIDE_TALL_IN)
    feet = {_hex(ln.get_color()) for ln in fig.axes[1].get_lines() if len(ln.get_xdata()) > 2}
    assert feet == {_hex(c) for c in LIMB_COLOURS}
    assert set(LIMB_COLOURS) <= set(SERIES)
    assert fig.get_suptitle().startswith("gait: joint schedule\n")


def test_figure_style_restores_rcparams_also_on_an_error():
    before = dict(matplotlib.rcParams)
    with figure_style():
        assert matplotlib.rcParams["font.size"] == RC["font.size"]
    with pytest.raises(RuntimeError), figure_style():
        raise RuntimeError("drawing failed")
    assert dict(matplotlib.rcParams) == before


PLOT_SNIPPET = """
import matplotlib
before = {k: repr(v) for k, v in matplotlib.rcParams.items()}
import morphomove, morphomove.viz
from morphomove.viz import compare_plot, experiment_plot, gait_plot, mission_plot, plan_plot
from morphomove.viz import style
after_import = {k: repr(v) for k, v in matplotlib.rcParams.items()}
from morphomove.gait.trajectory import foot_loop
from morphomove.robot import DEFAULT_PARAMS
gait_plot.save_gait_plot(__import__("sys").argv[1], foot_loop(0.12, DEFAULT_PARAMS), DEFAULT_PARAMS)
after_plot = {k: repr(v) for k, v in matplotlib.rcParams.items()}
changed = sorted(k for k in before if before[k] != after_import[k] or before[k] != after_plot[k])
print(changed)
"""


def test_importing_and_plotting_leave_rcparams_unchanged(tmp_path):
    """In a fresh process (nothing of morphomove imported yet): import every figure module,
    write a figure, compare the whole of ``matplotlib.rcParams``."""
    proc = subprocess.run(
        [sys.executable, "-c", PLOT_SNIPPET, str(tmp_path / "g.png")],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.strip().splitlines()[-1] == "[]"
    assert (tmp_path / "g.png").read_bytes()[:4] == b"\x89PNG"


def test_written_figures_use_the_style_resolution(tmp_path, wall):
    from PIL import Image

    from morphomove.viz.mission_plot import save_mission_plot
    from morphomove.viz.style import DPI

    sc, res = wall
    out = save_mission_plot(res, sc, tmp_path / "m.png")
    with Image.open(out) as im:
        assert im.size == (round(WIDE_IN[0] * DPI), round(WIDE_IN[1] * DPI))
