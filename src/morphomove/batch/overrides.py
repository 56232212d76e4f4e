"""Scenario overrides checked against the trials that read them: the keys a trial kind reads
(:func:`check_key`), a kind's base scenario parsed with them (:func:`validate`), and overrides
given to every trial of a batch (:func:`add_overrides`: ``experiment --set``).

The overrides themselves (dotted keys, YAML values) are those of
:mod:`morphomove.world.overrides`; a sweep file's keys and ``--set`` are checked here the same
way, before the first trial runs.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from typing import Any

from morphomove.batch.kinds import KindSetup, TrialKind, kind_of
from morphomove.batch.trial import Override, TrialSpec
from morphomove.errors import ScenarioError
from morphomove.world.overrides import (
    SET_ORIGIN,
    apply_overrides,
    attributed,
    check_dotted_key,
    overlapping,
    shown_assignment,
)
from morphomove.world.scenario import parse_scenario


def check_key(key: str, kind: TrialKind) -> None:
    """A dotted key of the sections ``kind`` trials read (names the key otherwise).

    Raises
    ------
    ScenarioError
        On ``key``: not a dotted key, or under a section the kind's trials do not read (a
        ``walk`` trial follows its experiment's path: no ``world.*``).
    """
    check_dotted_key(key)
    sections = kind.sections
    section = key.split(".")[0]
    if section not in sections:
        where = f"it reads keys under {', '.join(sections)}" if sections else "it takes no keys"
        raise ScenarioError(f"a {kind.name} trial does not read {section!r}; {where}", key)


def validate(base: dict[str, Any], overrides: Sequence[Override], where: str) -> None:
    """Parse the scenario ``base`` with ``overrides``; an error names ``where`` and the key.
    A kind without a base scenario (``{}``) takes no overrides: nothing to parse.

    Raises
    ------
    ScenarioError
        On ``where``, with the scenario's message (the key and what is wrong with it).
    """
    if not base:
        return
    try:
        parse_scenario(apply_overrides(base, overrides), "<sweep>")
    except ScenarioError as exc:
        raise ScenarioError(str(exc), where) from None


def check_overrides(
    overrides: Sequence[Override],
    kind: TrialKind,
    base: dict[str, Any],
    swept: Sequence[str] = (),
    origin: str = SET_ORIGIN,
) -> None:
    """Check overrides given to every trial of ``kind``: each key one its trials read
    (:func:`check_key`), none of the ``swept`` keys (a sweep file's ``grid:`` or ``random:``)
    and each valid alone on the kind's scenario ``base``.

    Raises
    ------
    ScenarioError
        (exit 2) On ``origin KEY=VALUE`` (:func:`~morphomove.world.overrides.attributed`).
    """
    for key, value in overrides:
        where = f"{origin} {shown_assignment(key, value)}"
        try:
            check_key(key, kind)
        except ScenarioError as exc:
            raise ScenarioError(str(exc).removeprefix(f"{key}: "), where) from None
        for other in swept:
            if overlapping(key, other):
                raise ScenarioError(
                    f"the sweep file sweeps {other}; {origin} fixes a key in every trial", where
                )
        if base:
            attributed(lambda ov: _parse(base, ov), ((key, value),), origin)


def _parse(base: dict[str, Any], overrides: Sequence[Override]) -> None:
    parse_scenario(apply_overrides(base, overrides), "<trial>")


def add_overrides(
    specs: Sequence[TrialSpec], overrides: Sequence[Override], origin: str = SET_ORIGIN
) -> list[TrialSpec]:
    """``specs`` with ``overrides`` appended to each one's own (so they are in its
    :attr:`~morphomove.batch.trial.TrialSpec.spec_hash`), checked before any trial runs, once
    per distinct trial setting: each alone (:func:`check_overrides`), then all of them on the
    trial's scenario with its own overrides first.

    Raises
    ------
    ScenarioError
        (exit 2) On ``origin KEY=VALUE`` (:func:`~morphomove.world.overrides.attributed`): a key
        the trial does not read, an unknown key or a bad value.
    """
    if not overrides:
        return list(specs)
    checked: set[tuple[Any, ...]] = set()
    for spec in specs:
        setting = (spec.kind, spec.experiment, spec.scenario, spec.sim, spec.overrides)
        if setting in checked:
            continue
        checked.add(setting)
        kind = kind_of(spec.kind)
        setup = KindSetup(spec.experiment or None, spec.scenario, None, spec.sim or None)
        base = kind.base_data(setup)
        check_overrides(overrides, kind, base, origin=origin)
        if base:
            own = spec.overrides
            attributed(lambda ov: _parse(base, (*own, *ov)), overrides, origin)  # noqa: B023
    return [replace(spec, overrides=(*spec.overrides, *overrides)) for spec in specs]
