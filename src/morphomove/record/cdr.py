"""Fast CDR serialisation of many messages of one fixed layout (``/tf``, ``/joint_states``).

A recording holds tens of thousands of messages whose layout never changes (the same frame
names, the same twelve joint names): only the numbers do. :class:`CdrTemplate` serialises one
message with :meth:`rosbags.typesys.store.Typestore.serialize_cdr`, in which every number is a
unique sentinel, finds where each sentinel landed in the bytes, and then writes the numbers of
all the messages into copies of those bytes at once (numpy: one fancy-indexed assignment per
field kind), instead of serialising one message object after the other.

Only numbers that sit at a fixed offset are templated: strings and sequence lengths must be
the same in every message (they are, by construction, in :mod:`morphomove.record.recorder`).
The round trip through the rosbags reader is checked by the tests.
"""

from __future__ import annotations

import struct
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

_SENTINEL_BASE = 0x7FA5_5A00_0000_0000
"""Bit pattern of the sentinel doubles: huge finite numbers (about 1e307) no real field holds."""

_STAMP_SENTINEL_SEC = 0x5A5A_0000
"""First sentinel of a stamp's ``sec`` field (int32), far above any simulated time."""

_STAMP_SENTINEL_NSEC = 0x5A5B_0000
"""First sentinel of a stamp's ``nanosec`` field (uint32; a real one is below 1e9 = 0x3B9A_CA00)."""


class Slots:
    """What a template's ``build`` function is handed: sentinel values to place in a message.

    ``value(i)`` is the sentinel of double slot ``i``; ``stamp(i)`` the ``(sec, nanosec)``
    sentinels of stamp slot ``i``. A template records how many of each were asked for.
    """

    def __init__(self) -> None:
        self.values = 0
        self.stamps = 0

    def value(self, i: int) -> float:
        """The sentinel double of slot ``i``."""
        self.values = max(self.values, i + 1)
        return float(struct.unpack("<d", struct.pack("<Q", _SENTINEL_BASE + i))[0])

    def stamp(self, i: int) -> tuple[int, int]:
        """The ``(sec, nanosec)`` sentinels of stamp slot ``i``."""
        self.stamps = max(self.stamps, i + 1)
        return _STAMP_SENTINEL_SEC + i, _STAMP_SENTINEL_NSEC + i


def _locate(raw: bytes, want: NDArray[np.uint64], what: str) -> NDArray[np.int64]:
    """Where each 8-byte little-endian pattern ``want[i]`` (increasing) lies in ``raw``: every
    byte alignment read as uint64 words at once (numpy), each pattern required exactly once."""
    k = len(want)
    where = np.full(k, -1, dtype=np.int64)
    seen = np.zeros(k, dtype=np.int64)
    for a in range(8):
        words = np.frombuffer(raw, dtype="<u8", count=(len(raw) - a) // 8, offset=a)
        slot = np.minimum(np.searchsorted(want, words), max(k - 1, 0))
        hit = np.flatnonzero(want[slot] == words) if k else np.zeros(0, np.int64)
        np.add.at(seen, slot[hit], 1)
        where[slot[hit]] = a + 8 * hit
    bad = np.flatnonzero(seen != 1)
    if len(bad):
        raise ValueError(
            f"{what} {int(bad[0])} does not occur exactly once in the serialised template"
        )
    return where


class CdrTemplate:
    """Serialise many messages of one layout: the numbers change, nothing else.

    Parameters
    ----------
    typestore : a rosbags typestore (``get_typestore(Stores.ROS2_HUMBLE)``)
    typename : the message type, e.g. ``"tf2_msgs/msg/TFMessage"``
    build : ``build(slots) -> message``: the message with ``slots.value(i)`` in every double
        field that changes and ``slots.stamp(i)`` in every stamp
    """

    def __init__(self, typestore: Any, typename: str, build: Callable[[Slots], Any]) -> None:
        slots = Slots()
        raw = bytes(typestore.serialize_cdr(build(slots), typename))
        self.typename = typename
        self.raw = np.frombuffer(raw, dtype=np.uint8)
        ids = np.arange(slots.values, dtype=np.uint64)
        self.value_offsets = _locate(raw, np.uint64(_SENTINEL_BASE) + ids, "value slot")
        # a stamp's sec (int32) and nanosec (uint32) lie side by side: one uint64 word
        ids = np.arange(slots.stamps, dtype=np.uint64)
        sec = np.uint64(_STAMP_SENTINEL_SEC) + ids
        nsec = np.uint64(_STAMP_SENTINEL_NSEC) + ids
        self.sec_offsets = _locate(raw, sec | (nsec << np.uint64(32)), "stamp slot")
        self.nsec_offsets = self.sec_offsets + 4
        # the byte columns of every slot, in slot order: one fancy assignment per field
        self._value_bytes = (self.value_offsets[:, None] + np.arange(8)).reshape(-1)
        self._sec_bytes = (self.sec_offsets[:, None] + np.arange(4)).reshape(-1)
        self._nsec_bytes = (self.nsec_offsets[:, None] + np.arange(4)).reshape(-1)

    def render(self, values: NDArray[np.float64], stamps_ns: NDArray[Any]) -> NDArray[np.uint8]:
        """``(N, size)`` bytes of N messages.

        Parameters
        ----------
        values : (N, value slots) the doubles, slot by slot
        stamps_ns : (N,) or (N, stamp slots) the stamps [ns]; one column is used for every slot
        """
        values = np.ascontiguousarray(values, dtype="<f8").reshape(len(values), -1)
        n = values.shape[0]
        if values.shape[1] != len(self.value_offsets):
            raise ValueError(
                f"{values.shape[1]} values per message, the template has {len(self.value_offsets)}"
            )
        stamps = np.asarray(stamps_ns, dtype=np.int64).reshape(n, -1)
        if stamps.shape[1] == 1 and len(self.sec_offsets) > 1:
            stamps = np.repeat(stamps, len(self.sec_offsets), axis=1)
        out = np.tile(self.raw, (n, 1))
        out[:, self._value_bytes] = values.view(np.uint8).reshape(n, -1)
        if len(self.sec_offsets):
            sec = (stamps // 1_000_000_000).astype("<i4")
            nsec = (stamps % 1_000_000_000).astype("<u4")
            out[:, self._sec_bytes] = sec.view(np.uint8).reshape(n, -1)
            out[:, self._nsec_bytes] = nsec.view(np.uint8).reshape(n, -1)
        return out
