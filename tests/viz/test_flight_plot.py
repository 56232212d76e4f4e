from morphomove.mission.flight_experiments import run_flight_experiment
from morphomove.viz.flight_plot import flight_figure, save_flight_plot


def test_flight_figure_has_the_error_per_controller_the_thrusts_and_the_reach(tmp_path):
    run = run_flight_experiment("flight-reach", "cascaded", seed=0)
    fig = flight_figure([run])
    err, thrust = fig.axes
    labels = [t.get_text() for t in err.get_legend().get_texts()]
    assert any(s.startswith("cascaded: RMSE") for s in labels) and "reach" in labels
    (line,) = [ln for ln in err.get_lines() if ln.get_label().startswith("cascaded")]
    assert len(line.get_xdata()) == len(run.poses)
    rotors = [ln for ln in thrust.get_lines() if len(ln.get_xdata()) == len(run.poses)]
    assert len(rotors) == run.thrusts_n.shape[1] == 6
    assert run.thrusts_n.max() > 0  # the commands, not zeros
    out = save_flight_plot([run], tmp_path / "f.png")
    assert out.read_bytes()[:4] == b"\x89PNG"
    assert list(tmp_path.iterdir()) == [out]
