import pytest

from morphomove.batch.seeds import spawn_seeds
from morphomove.batch.sweep import make_sweep
from morphomove.errors import ScenarioError


def test_a_grid_is_every_combination_times_controllers_times_seeds():
    sweep = make_sweep(
        {
            "controllers": ["mpc", "open-loop"],
            "seeds": 3,
            "seed": 5,
            "grid": {"controller.horizon": [2, 3, 4], "simulator.disturbance": ["none", "rough"]},
        }
    )
    assert len(sweep.cells) == 6 and len(sweep.trials) == 36
    assert sweep.cells[1] == (("controller.horizon", 2), ("simulator.disturbance", "rough"))
    assert [t.spec.seed for t in sweep.trials[:3]] == spawn_seeds(5, 3)
    assert [t.index for t in sweep.trials] == list(range(36))
    assert len({t.spec.spec_hash for t in sweep.trials}) == 36
    assert make_sweep({"seeds": 2}, seed=9).trials[0].spec.seed == spawn_seeds(9, 2)[0]


def test_a_random_sample_is_drawn_from_the_root_seed():
    data = {
        "random": {
            "samples": 5,
            "params": {
                "controller.r": {"loguniform": [0.05, 2.0]},
                "controller.horizon": {"integers": [2, 4]},
                "simulator.disturbance": {"choice": ["default", "rough"]},
            },
        }
    }
    a, b = make_sweep(data, seed=1), make_sweep(data, seed=1)
    assert a.cells == b.cells and a.cells != make_sweep(data, seed=2).cells
    for cell in a.cells:
        values = dict(cell)
        assert 0.05 <= values["controller.r"] <= 2.0
        assert values["controller.horizon"] in (2, 3, 4)
        assert values["simulator.disturbance"] in ("default", "rough")


@pytest.mark.parametrize(
    ("data", "key"),
    [
        ({"grid": {"controller.horizn": [3]}}, "grid.controller.horizn"),
        ({"grid": {"controller.horizon": [3, 1]}}, "grid.controller.horizon"),
        ({"grid": {"planner.objective": ["energy"]}}, "planner.objective"),  # not in a walk
        ({"grid": {"robot.mass_kgg": [9.0]}}, "grid.robot.mass_kgg"),
        ({"grid": {"controller.r": []}}, "grid.controller.r"),
        ({"fixed": {"simulator.disturbance": "harsh"}}, "fixed.simulator.disturbance"),
        ({"grid": {"controller..r": [1.0]}}, "controller..r"),
        ({"controllers": ["pid"]}, "controllers"),
        ({"sim": "unity"}, "sim"),
        ({"seeds": 0}, "seeds"),
        ({"grids": {}}, "grids"),
        ({"random": {"samples": 2, "params": {"controller.r": {"uniform": [2, 1]}}}}, "random"),
        ({"kind": "plan", "grid": {"world.resolution_m": [0.1]}}, "scenario"),
        ({"kind": "plan", "scenario": "paper-barrier", "seeds": 3}, "seeds"),
    ],
)
def test_bad_sweeps_are_refused_up_front_naming_the_key(data, key):
    with pytest.raises(ScenarioError) as info:
        make_sweep(data)
    assert key in str(info.value)


def test_plan_sweeps_take_the_planner_and_world_keys():
    sweep = make_sweep(
        {
            "kind": "plan",
            "scenario": "paper-barrier",
            "grid": {"planner.objective": ["paper", "energy"], "world.resolution_m": [0.1]},
        }
    )
    assert len(sweep.trials) == 2 and sweep.metric == "energy_j"
    with pytest.raises(ScenarioError, match=r"world\.resolution_m"):
        make_sweep(
            {"kind": "plan", "scenario": "paper-barrier", "grid": {"world.resolution_m": [0]}}
        )
