import json
import math

import numpy as np
import pytest

from morphomove.cli import main
from morphomove.robot import DEFAULT_PARAMS

P = DEFAULT_PARAMS


def test_gait_json_and_plot(tmp_path, capsys):
    out, png = tmp_path / "gait.json", tmp_path / "gait.png"
    assert main(["gait", "--step-length", "0.15", "--plot", str(png), "--json", str(out)]) == 0
    text = capsys.readouterr().out
    assert "a_max = 0.1830 m" in text and "theta1" in text
    assert png.stat().st_size > 10_000
    d = json.loads(out.read_text())
    assert d["a_max_m"] == pytest.approx(0.1830, abs=5e-5)
    assert d["step_length_m"] == 0.15
    foot = np.asarray(d["foot"])
    t1, t2 = np.asarray(d["theta1_rad"]), np.asarray(d["theta2_rad"])
    assert foot.shape == (200, 2) and t1.shape == t2.shape == (200,)
    # the angles are eqs. (IK1)-(IK3) of the foot samples, and inside Table I's limits
    lf, lt = P.femur_m, P.tibia_m
    for (x, z), a1, a2 in zip(foot[::17], t1[::17], t2[::17], strict=True):
        c = (x * x + z * z - lf**2 - lt**2) / (2 * lf * lt)
        e2 = -math.acos(c)
        e1 = math.atan2(z, x) - math.atan2(lt * math.sin(e2), lf + lt * math.cos(e2))
        assert (a1, a2) == pytest.approx((e1, e2), abs=1e-12)
    assert np.all((t1 >= -math.pi / 2) & (t1 <= 0) & (t2 >= -math.pi / 2) & (t2 <= 0))
    # one closed loop: stance on the ground over 0.15 m, no jump when closing it
    assert np.all(foot[:, 1] >= -P.body_height_m - 1e-12)
    ring = np.vstack([foot, foot[:1]])
    assert np.linalg.norm(np.diff(ring, axis=0), axis=1).max() < 0.01
    st = np.asarray(d["in_stance"])
    assert np.ptp(foot[st, 0]) == pytest.approx(0.15 * 99 / 100, abs=1e-9)


@pytest.mark.parametrize("bad", ["0.2", "0", "-0.1", "nan", "inf"])
def test_bad_step_length_exits_2_and_gives_a_max(bad, tmp_path, capsys):
    out = tmp_path / "g.json"
    assert main(["gait", "--step-length", bad, "--json", str(out)]) == 2
    err = capsys.readouterr().err
    assert "--step-length" in err and "a_max = 0.1830 m" in err
    assert not out.exists()


def test_default_step_length(capsys):
    assert main(["gait"]) == 0
    assert "a = 0.1500 m" in capsys.readouterr().out


def test_schedule_plot(tmp_path, capsys):
    png = tmp_path / "sched.png"
    assert main(["gait", "--step-length", "0.1", "--schedule-plot", str(png)]) == 0
    assert "4 sub-steps, 7.0 s" in capsys.readouterr().out
    assert png.stat().st_size > 10_000


def test_a_failing_json_replaces_no_earlier_output(tmp_path, capsys, monkeypatch):
    import morphomove.cli.gait as gait_cli

    png, sched, out = tmp_path / "g.png", tmp_path / "s.png", tmp_path / "g.json"
    for path in (png, sched, out):
        path.write_text("old")
    monkeypatch.setattr(gait_cli, "_gait_json", lambda *args: {"bad": float("nan")})
    argv = ["gait", "--plot", str(png), "--schedule-plot", str(sched), "--json", str(out)]
    assert main(argv) == 1
    assert [p.read_text() for p in (png, sched, out)] == ["old"] * 3
    assert sorted(p.name for p in tmp_path.iterdir()) == ["g.json", "g.png", "s.png"]
    assert "wrote" not in capsys.readouterr().out
