import json

import pytest

from morphomove.batch.backends import LocalBackend
from morphomove.batch.tables import ablation, paper_table
from morphomove.batch.trial import TrialFailedError


def test_paper_table_is_the_same_on_two_workers():
    lines_1: list[str] = []
    lines_2: list[str] = []
    one = paper_table(seeds=2, progress=lines_1.append)
    two = paper_table(seeds=2, progress=lines_2.append, backend=LocalBackend(2))
    assert json.dumps(one.to_json()) == json.dumps(two.to_json())
    assert lines_1 == lines_2 and lines_1[0].startswith("seed 0 mpc: RMSE")


def test_ablation_is_the_same_on_two_workers():
    one = ablation("kinematic", seeds=2, causes=["heading"])
    two = ablation("kinematic", seeds=2, causes=["heading"], backend=LocalBackend(2))
    assert json.dumps(one.to_json()) == json.dumps(two.to_json())


def test_a_failed_run_stops_the_table_with_its_exit_code():
    with pytest.raises(TrialFailedError) as info:
        paper_table(seeds=1, sensor="sonar")
    assert info.value.exit_code == 2 and "sonar" in str(info.value)


@pytest.mark.slow
def test_the_flight_table_is_the_same_on_two_workers():
    from morphomove.batch.tables import flight_table

    kw = {"seeds": 1, "experiments": ["flight-line"], "controllers": ["cascaded", "mpc"]}
    lines: list[str] = []
    one = flight_table("twin", progress=lines.append, **kw)
    two = flight_table("twin", backend=LocalBackend(2), **kw)
    assert json.dumps(one.to_json()) == json.dumps(two.to_json())
    assert [r.controller for r in one.runs] == ["cascaded", "mpc"]
    assert lines[0].startswith("flight-line cascaded seed 0: RMSE")
