"""The "Running on the robot" page lists every topic of the table with its type, rate and QoS
as :mod:`morphomove.ros2.topics` has them (the meaning column is the table's description when
the page was written; its wording may lag), and keeps the sections others fill."""

from __future__ import annotations

from pathlib import Path

from morphomove.ros2.topics import ROBOT_TOPICS, TF_TOPICS

PAGE = Path(__file__).resolve().parents[2] / "docs" / "guide" / "ros2.md"


def test_every_topic_row_matches_the_table() -> None:
    text = PAGE.read_text()
    rows = {
        line.split("|")[1].strip().strip("`"): [c.strip() for c in line.split("|")[1:-1]]
        for line in text.splitlines()
        if line.startswith("| `/")
    }
    for t in ROBOT_TOPICS + TF_TOPICS:
        assert t.name in rows, f"{t.name} is not on the page"
        _, type_name, side, rate, qos, meaning = rows[t.name]
        assert type_name.strip("`") == t.type_name
        assert side == ("subscribes" if t.direction == "in" else "publishes")
        assert rate == (f"{t.rate_hz:g} Hz" if t.rate_hz else rate)
        assert qos == t.qos
        assert meaning
    assert set(rows) == {t.name for t in ROBOT_TOPICS + TF_TOPICS}


def test_the_page_keeps_the_sections_the_lead_fills() -> None:
    text = PAGE.read_text()
    for heading in ("## The follower", "## The mission", "## Differences from the authors' nodes"):
        assert heading in text
