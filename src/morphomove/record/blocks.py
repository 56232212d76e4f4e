"""Serialised messages of one channel as arrays: times, payloads one after the other, offsets.

A recording holds tens of thousands of messages, most of them rows of one CDR template
(:class:`~morphomove.record.cdr.CdrTemplate`): a :class:`MessageBlock` keeps them as the arrays
the template rendered, so that ordering them by time (:meth:`MessageBlock.concat`) and handing
them to the MCAP writer (:func:`morphomove.record.mcap_writer.write_mcap`) copies whole arrays,
not one Python object per message.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["MessageBlock", "block_starts", "cat"]


def cat(parts: Sequence[NDArray[Any]], dtype: Any) -> NDArray[Any]:
    """``np.concatenate`` of ``parts`` as ``dtype``, empty for no parts."""
    return np.concatenate(parts).astype(dtype, copy=False) if parts else np.zeros(0, dtype)


@dataclass(frozen=True, eq=False)
class MessageBlock:
    """Serialised messages of one channel.

    Attributes
    ----------
    t_ns : (N,) int64 array
        Each message's time [ns] (the MCAP log and publish time).
    data : (bytes,) uint8 array
        The payloads, one after the other.
    offsets : (N + 1,) int64 array
        Payload ``i`` is ``data[offsets[i]:offsets[i + 1]]``.
    """

    t_ns: NDArray[np.int64]
    data: NDArray[np.uint8]
    offsets: NDArray[np.int64]

    @classmethod
    def rows(cls, t_ns: NDArray[Any], rows: NDArray[np.uint8]) -> MessageBlock:
        """One message per row of ``rows`` (N, size), e.g. a CDR template's render."""
        rows = np.ascontiguousarray(rows, dtype=np.uint8)
        n, size = rows.shape
        return cls(
            np.asarray(t_ns, dtype=np.int64).reshape(n),
            rows.reshape(-1),
            np.arange(n + 1, dtype=np.int64) * size,
        )

    @classmethod
    def of(cls, messages: Sequence[tuple[int, bytes]]) -> MessageBlock:
        """A block of ``(time [ns], payload)`` pairs."""
        sizes = [len(raw) for _, raw in messages]
        return cls(
            np.array([t for t, _ in messages], dtype=np.int64),
            np.frombuffer(b"".join(raw for _, raw in messages), dtype=np.uint8),
            np.concatenate([[0], np.cumsum(sizes, dtype=np.int64)]).astype(np.int64),
        )

    @classmethod
    def concat(cls, blocks: Sequence[MessageBlock]) -> MessageBlock:
        """The messages of ``blocks`` in one block, in time order (stable: equal times keep
        the blocks' order)."""
        if len(blocks) == 1 and bool(np.all(np.diff(blocks[0].t_ns) >= 0)):
            return blocks[0]
        t = cat([b.t_ns for b in blocks], np.int64)
        starts = cat(block_starts(blocks), np.int64)
        sizes = cat([np.diff(b.offsets) for b in blocks], np.int64)
        data = cat([b.data for b in blocks], np.uint8)
        order = np.argsort(t, kind="stable")
        if np.array_equal(order, np.arange(len(t))):
            return cls(t, data, np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64))
        mv = memoryview(data.tobytes())
        joined = b"".join(mv[starts[i] : starts[i] + sizes[i]] for i in order)
        return cls(
            t[order],
            np.frombuffer(joined, dtype=np.uint8),
            np.concatenate([[0], np.cumsum(sizes[order])]).astype(np.int64),
        )

    def __len__(self) -> int:
        return len(self.t_ns)

    def message(self, i: int) -> bytes:
        """Payload ``i``."""
        return self.data[self.offsets[i] : self.offsets[i + 1]].tobytes()


def block_starts(blocks: Sequence[MessageBlock]) -> list[NDArray[np.int64]]:
    """Where each message of ``blocks`` starts in the blocks' data concatenated, block by
    block."""
    base = np.cumsum([0] + [len(b.data) for b in blocks[:-1]])
    return [b.offsets[:-1] + o for b, o in zip(blocks, base, strict=True)]
