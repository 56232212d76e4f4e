from morphomove.viz.sweep_plot import save_sweep_plot, sweep_figure


def _summary(keys, cells):
    return {
        "kind": "walk",
        "experiment": "straight-line",
        "metric": "rmse_m",
        "keys": keys,
        "cells": cells,
        "trials": 4 * len(cells),
        "failed": 0,
        "seeds": 4,
        "seed": 0,
    }


def _cell(controller, params, mean):
    stats = {"mean": mean, "std": 0.001, "p25": mean - 0.001, "p75": mean + 0.001}
    return {"controller": controller, "params": params, "metrics": {"rmse_m": stats}}


def test_one_line_per_value_of_the_other_keys_and_controller(tmp_path):
    cells = [
        _cell(ctl, {"controller.r": r, "simulator.disturbance": d}, 0.01 * r)
        for ctl in ("mpc", "open-loop")
        for d in ("none", "rough")
        for r in (2.0, 0.2, 1.0)
    ]
    fig = sweep_figure(_summary(["controller.r", "simulator.disturbance"], cells))
    ax = fig.axes[0]
    assert len(ax.get_lines()) == 4 and ax.get_xlabel() == "controller.r"
    x, y = ax.get_lines()[0].get_data()
    assert list(x) == [0.2, 1.0, 2.0]  # sorted along the parameter
    assert list(y) == [0.2, 1.0, 2.0]  # 0.01 r m in cm
    assert "cm" in ax.get_ylabel()
    assert save_sweep_plot(_summary(["controller.r"], cells[:3]), tmp_path / "s.png").exists()


def test_text_values_are_categories():
    cells = [_cell("mpc", {"simulator.sensor": s}, 0.01) for s in ("ideal", "mocap")]
    ax = sweep_figure(_summary(["simulator.sensor"], cells)).axes[0]
    assert [t.get_text() for t in ax.get_xticklabels()] == ["ideal", "mocap"]
