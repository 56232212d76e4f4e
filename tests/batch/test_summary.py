import numpy as np

from morphomove.batch.summary import (
    PERCENTILES,
    columns_stats,
    format_summary,
    metric_stats,
    percentiles,
    summarise,
)


def test_stats_are_numpy_mean_std_and_percentiles():
    values = [0.1, 0.4, 0.2, 0.9]
    s = metric_stats(values)
    assert s["mean"] == np.mean(values) and s["std"] == np.std(values)
    assert [s[f"p{p}"] for p in PERCENTILES] == list(np.percentile(values, PERCENTILES))


def test_groups_are_cells_and_controllers_and_failures_are_counted_not_averaged():
    rows = [
        {"trial": 0, "cell": 0, "controller": "mpc", "status": "ok", "outcome": "reached",
         "k": 1, "rmse_m": 0.1, "elapsed_s": 5.0},
        {"trial": 1, "cell": 0, "controller": "mpc", "status": "failed", "outcome": "",
         "k": 1, "rmse_m": None, "elapsed_s": 1.0},
        {"trial": 2, "cell": 0, "controller": "mpc", "status": "ok", "outcome": "reached",
         "k": 1, "rmse_m": 0.3, "elapsed_s": 2.0},
        {"trial": 3, "cell": 1, "controller": "mpc", "status": "ok", "outcome": "missed_goal",
         "k": 2, "rmse_m": 0.5, "elapsed_s": 2.0},
    ]  # fmt: skip
    groups = summarise(rows, ["k"])
    assert [(g["cell"], g["trials"], g["failed"]) for g in groups] == [(0, 3, 1), (1, 1, 0)]
    assert groups[0]["metrics"]["rmse_m"]["mean"] == np.mean([0.1, 0.3])
    assert "elapsed_s" not in groups[0]["metrics"] and "k" not in groups[0]["metrics"]
    assert groups[0]["params"] == {"k": 1} and groups[1]["outcomes"] == {"missed_goal": 1}
    assert "0.2" in format_summary(groups, "rmse_m", ["k"])


def test_stacked_columns_give_each_column_s_own_numbers():
    rng = np.random.default_rng(3)
    columns = {f"m{i}": list(rng.normal(size=n)) for i, n in enumerate([10, 10, 37, 1, 10, 200])}
    stacked = columns_stats(columns)
    assert list(stacked) == list(columns)
    for name, values in columns.items():
        assert stacked[name] == metric_stats(values)  # exactly, not approximately


def test_percentiles_are_numpy_s_to_the_bit():
    rng = np.random.default_rng(7)
    for n in [1, 2, 3, 4, 5, 11, 20, 21, 99, 100, 1000]:
        rows = rng.normal(size=(3, n)) * 10.0 ** rng.integers(-6, 6, size=(3, 1))
        rows[2] = np.round(rows[2], 1)  # ties
        got = percentiles(rows)
        assert got.shape == (len(PERCENTILES), 3)
        assert np.array_equal(got, np.percentile(rows, PERCENTILES, axis=1)), n
