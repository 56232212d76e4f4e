import json

import pytest

from morphomove.batch.tables import ablation
from morphomove.cli import main
from morphomove.errors import ScenarioError
from morphomove.mission.ablation import ALL, IDEAL
from morphomove.robot import DEFAULT_PARAMS
from morphomove.sim.kinematic import SLIP_CAUSES, SlipModel
from morphomove.sim.registry import make_plant, plant_causes


def test_kinematic_causes_are_the_slip_model_fields_and_only_turns_one_on():
    assert plant_causes("kinematic") == tuple(SLIP_CAUSES)
    alone = SlipModel.only("heading", "default")
    assert alone.heading_sigma_rad == SlipModel.default().heading_sigma_rad > 0
    assert alone.lateral_sigma_m == alone.step_length_sigma_m == 0.0
    assert alone.pair_stride_sigma == alone.pair_direction_sigma_rad == 0.0
    plant = make_plant("kinematic", DEFAULT_PARAMS, seed=0, cause="lateral")
    assert plant.slip == SlipModel.only("lateral")  # type: ignore[attr-defined]
    assert plant.capabilities.disturbance == "custom"
    rough = make_plant("kinematic", DEFAULT_PARAMS, seed=0, disturbance="rough")
    assert rough.capabilities.disturbance == "rough"


def test_an_unknown_cause_is_refused_naming_the_key():
    with pytest.raises(ScenarioError) as exc:
        make_plant("kinematic", DEFAULT_PARAMS, seed=0, cause="zero_offset")
    assert exc.value.key == "cause" and "heading" in str(exc.value)
    with pytest.raises(ScenarioError):
        ablation("kinematic", seeds=1, causes=["gremlins"])


def test_ablation_rows_ideal_all_and_each_cause_alone():
    table = ablation("kinematic", seeds=2, causes=["heading", "pair_direction"])
    assert list(table.stats) == [IDEAL, ALL, "heading", "pair_direction"]
    ol = {row: per["open-loop"]["rmse_m"].mean for row, per in table.stats.items()}
    assert ol[IDEAL] < 1e-12  # the ideal stepping model ends every cycle on the line
    assert ol["heading"] > 0 and ol["pair_direction"] > 0 and ol[ALL] > 0
    assert len(table.runs) == 4 * 2
    doc = table.to_json()
    assert doc["rows"]["heading"]["open-loop"]["rmse_m"]["mean"] == ol["heading"]
    assert {r["cause"] for r in doc["per_seed"]} == set(ol)
    assert "heading" in table.format()


def test_ablation_cli_writes_json_and_figure_and_refuses_bad_causes(tmp_path, capsys):
    out, png = tmp_path / "a.json", tmp_path / "a.png"
    args = ["experiment", "ablation", "--sim", "kinematic", "--seeds", "2", "--cause", "lateral"]
    assert main([*args, "--json", str(out), "--plot", str(png)]) == 0
    doc = json.loads(out.read_text())
    assert list(doc["rows"]) == [IDEAL, ALL, "lateral"] and png.stat().st_size > 10_000
    assert "Ablation" in capsys.readouterr().out
    assert main([*args[:-1], "zero_offset"]) == 2
    err = capsys.readouterr().err
    assert "cause" in err and "'zero_offset'" in err and "lateral" in err


def test_one_cause_alone_on_a_straight_line_run(tmp_path):
    out = tmp_path / "s.json"
    args = ["experiment", "straight-line", "--controller", "open-loop", "--cause", "heading"]
    assert main([*args, "--json", str(out)]) == 0
    assert json.loads(out.read_text())["cause"] == "heading"
    assert main([*args, "--cause", "lateral"]) == 2  # one at a time outside the ablation


def test_twin_offers_its_imperfection_causes_one_at_a_time():
    pytest.importorskip("mujoco")
    from morphomove.sim.twin.imperfections import CAUSES

    assert plant_causes("twin") == CAUSES
    plant = make_plant("twin", DEFAULT_PARAMS, seed=0, cause="zero_offset")
    assert plant.imperfections.active() == ("zero_offset",)  # type: ignore[attr-defined]
    assert plant.capabilities.disturbance == "custom"
