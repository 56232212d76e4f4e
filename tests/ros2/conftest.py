"""Every test here that opens a ROS 2 graph gets a random ``ROS_DOMAIN_ID`` of its own and
discovery limited to this machine, so parallel runs never cross-talk."""

from __future__ import annotations

import os
import random

import pytest


@pytest.fixture
def ros_domain(monkeypatch: pytest.MonkeyPatch) -> int:
    """A random ``ROS_DOMAIN_ID`` (1-100) and ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` for
    this test and the processes it starts; the domain id."""
    domain = random.SystemRandom().randint(1, 100)
    monkeypatch.setenv("ROS_DOMAIN_ID", str(domain))
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    monkeypatch.delenv("ROS_LOCALHOST_ONLY", raising=False)
    assert os.environ["ROS_DOMAIN_ID"] == str(domain)
    return domain
