"""Writing an MCAP file whole from message arrays: every message of every channel at once.

A recording holds tens of thousands of messages, most of them of one fixed layout; writing them
one by one through a per-message writer (``rosbags``' or ``mcap``'s ``add_message``) costs a
few microseconds each in Python, more than serialising them did. :func:`write_mcap` takes each
channel's messages as one :class:`MessageBlock` (times and concatenated payloads), orders all
of them by time with numpy, lays out the message records of each chunk as one byte string
(their fixed 31-byte headers from a packed numpy record array), compresses each chunk with
zstd and writes the file's framing with the ``mcap`` package's record classes
(:mod:`mcap.records`: header, schemas, channels, chunks, chunk indexes, statistics, summary
offsets, footer), so the result is what :class:`mcap.writer.Writer` writes for the same
messages: chunks of about :data:`CHUNK_BYTES`, a message index per channel and chunk, and a
summary that readers use to seek.

The layout follows the MCAP specification (https://mcap.dev/spec): message record = opcode
``0x05``, record length (uint64), channel id (uint16), sequence (uint32), log time and publish
time (uint64, here both the message time), payload.
"""

from __future__ import annotations

import os
import struct
import zlib
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["CHUNK_BYTES", "ZSTD_LEVEL", "ChannelSpec", "MessageBlock", "write_mcap"]

CHUNK_BYTES = 1 << 20
"""Uncompressed size after which a chunk is closed [bytes]: 1 MiB, the chunk size of
``mcap.writer.Writer`` and of rosbags' MCAP storage."""

ZSTD_LEVEL = 1
"""zstd compression level of the chunks. Measured on the default mission's bag on the twin
(40 683 messages): level 1 gives 8.6 MB in 0.24 s for the whole write, the default level 3
gives 8.1 MB in 0.38 s; 6 % more disk for a third less time."""

_MAGIC = b"\x89MCAP0\r\n"
"""The MCAP magic bytes (start and end of a file)."""

_OP_MESSAGE = 0x05
_OP_MESSAGE_INDEX = 0x07

_MESSAGE_HEADER = np.dtype(
    [
        ("opcode", "u1"),
        ("length", "<u8"),
        ("channel", "<u2"),
        ("sequence", "<u4"),
        ("log_time", "<u8"),
        ("publish_time", "<u8"),
    ]
)
"""A message record's header, packed (31 bytes); ``length`` counts what follows it."""
_HEADER_BYTES = _MESSAGE_HEADER.itemsize
_AFTER_LENGTH = _HEADER_BYTES - 9
"""Header bytes counted by the record length (channel, sequence, two times)."""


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
        t = _cat([b.t_ns for b in blocks], np.int64)
        base = np.cumsum([0] + [len(b.data) for b in blocks[:-1]])
        starts = _cat([b.offsets[:-1] + o for b, o in zip(blocks, base, strict=True)], np.int64)
        sizes = _cat([np.diff(b.offsets) for b in blocks], np.int64)
        data = _cat([b.data for b in blocks], np.uint8)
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


@dataclass(frozen=True)
class ChannelSpec:
    """One channel of an MCAP file and its schema.

    Attributes
    ----------
    topic : the channel's topic
    schema_name : the schema's name (the message type, e.g. ``tf2_msgs/msg/TFMessage``)
    schema_encoding : ``ros2msg`` for ROS 2 ``.msg`` definitions
    schema_data : the schema (the message definition and its dependencies)
    message_encoding : ``cdr`` for ROS 2
    metadata : the channel's metadata (rosbag2: ``offered_qos_profiles``)
    """

    topic: str
    schema_name: str
    schema_encoding: str
    schema_data: bytes
    message_encoding: str
    metadata: dict[str, str] = field(default_factory=dict)


def _cat(parts: Sequence[NDArray[Any]], dtype: Any) -> NDArray[Any]:
    """``np.concatenate`` as ``dtype``, empty for no parts."""
    return np.concatenate(parts).astype(dtype, copy=False) if parts else np.zeros(0, dtype)


def _record(opcode: int, body: bytes) -> bytes:
    return struct.pack("<BQ", opcode, len(body)) + body


def _message_index(channel_id: int, times: NDArray[np.int64], offsets: NDArray[np.int64]) -> bytes:
    pairs = np.column_stack([times, offsets]).astype("<u8").tobytes()
    return _record(_OP_MESSAGE_INDEX, struct.pack("<HI", channel_id, len(pairs)) + pairs)


def write_mcap(
    path: str | os.PathLike[str],
    channels: Sequence[ChannelSpec],
    blocks: Sequence[MessageBlock],
    metadata: dict[str, dict[str, str]] | None = None,
    profile: str = "ros2",
    library: str = "morphomove",
) -> None:
    """Write a new MCAP file at ``path``: channel ``channels[c]`` (id ``c + 1``) carries the
    messages of ``blocks[c]``.

    Messages of all channels are written in time order (equal times: in channel order, then
    in block order), in zstd chunks of about :data:`CHUNK_BYTES`, the schemas and channels at
    the start of the first chunk and again in the summary; ``metadata`` becomes metadata records
    (``{name: {key: value}}``, rosbag2 stores its ``serialized_metadata`` so).

    Raises
    ------
    FileExistsError
        When ``path`` exists (the file is created exclusively).
    """
    import zstandard
    from mcap.data_stream import RecordBuilder
    from mcap.records import (
        Channel,
        Chunk,
        ChunkIndex,
        DataEnd,
        Footer,
        Header,
        Metadata,
        MetadataIndex,
        Schema,
        Statistics,
        SummaryOffset,
    )

    if len(channels) != len(blocks):
        raise ValueError(f"{len(channels)} channels but {len(blocks)} message blocks")
    schema_ids: dict[str, int] = {}
    schemas: list[Schema] = []
    for ch in channels:
        if ch.schema_name not in schema_ids:
            schema_ids[ch.schema_name] = len(schemas) + 1
            schemas.append(
                Schema(
                    schema_ids[ch.schema_name], ch.schema_data, ch.schema_encoding, ch.schema_name
                )
            )
    chans = [
        Channel(c + 1, ch.topic, ch.message_encoding, dict(ch.metadata), schema_ids[ch.schema_name])
        for c, ch in enumerate(channels)
    ]

    # every message in time order, then channel, then its place in its block
    n_per = np.array([len(b) for b in blocks], dtype=np.int64)
    t = _cat([b.t_ns for b in blocks], np.int64)
    cid = np.repeat(np.arange(1, len(blocks) + 1, dtype=np.int64), n_per)
    place = _cat([np.arange(k) for k in n_per], np.int64)
    size = _cat([np.diff(b.offsets) for b in blocks], np.int64)
    base = np.cumsum([0] + [len(b.data) for b in blocks[:-1]])
    start = _cat([b.offsets[:-1] + o for b, o in zip(blocks, base, strict=True)], np.int64)
    order = np.lexsort((place, cid, t))
    t, cid, size, start = t[order], cid[order], size[order], start[order]
    n = len(t)
    headers = np.zeros(n, dtype=_MESSAGE_HEADER)
    headers["opcode"] = _OP_MESSAGE
    headers["length"] = _AFTER_LENGTH + size
    headers["channel"] = cid
    headers["log_time"] = t
    headers["publish_time"] = t
    # numpy arrays export the buffer protocol: slices of these views copy nothing
    head = memoryview(headers.view(np.uint8))  # type: ignore[arg-type]
    data = _cat([b.data for b in blocks], np.uint8)
    payload = memoryview(data)  # type: ignore[arg-type]
    record_at = np.concatenate([[0], np.cumsum(_HEADER_BYTES + size)]).astype(np.int64)
    chunk_of = record_at[:-1] // CHUNK_BYTES
    cuts = np.flatnonzero(np.diff(chunk_of)) + 1
    bounds = np.concatenate([[0], cuts, [n]]).astype(np.int64) if n else np.zeros(1, np.int64)

    out = RecordBuilder()
    prefix = RecordBuilder()
    for s in schemas:
        s.write(prefix)
    for c in chans:
        c.write(prefix)
    prefix_bytes = prefix.end()
    compressor = zstandard.ZstdCompressor(level=ZSTD_LEVEL)
    chunk_indexes: list[Any] = []
    with open(path, "xb") as f:
        f.write(_MAGIC)
        Header(profile, library).write(out)
        f.write(out.end())
        pos = f.tell()
        for k in range(len(bounds) - 1):
            a, b = int(bounds[k]), int(bounds[k + 1])
            lead = prefix_bytes if k == 0 else b""
            parts: list[bytes | memoryview] = [lead]
            for i, at, n_bytes in zip(
                range(a, b), start[a:b].tolist(), size[a:b].tolist(), strict=True
            ):
                parts.append(head[i * _HEADER_BYTES : (i + 1) * _HEADER_BYTES])
                parts.append(payload[at : at + n_bytes])
            raw = b"".join(parts)
            packed = compressor.compress(raw)
            chunk = Chunk(
                compression="zstd",
                data=packed,
                message_start_time=int(t[a:b].min()),
                message_end_time=int(t[a:b].max()),
                uncompressed_crc=zlib.crc32(raw),
                uncompressed_size=len(raw),
            )
            chunk.write(out)
            chunk_bytes = out.end()
            chunk_start = pos
            f.write(chunk_bytes)
            pos += len(chunk_bytes)
            in_chunk = record_at[a:b] - record_at[a] + len(lead)
            index_offsets: dict[int, int] = {}
            index_start = pos
            for ch_id in np.unique(cid[a:b]):
                sel = cid[a:b] == ch_id
                rec = _message_index(int(ch_id), t[a:b][sel], in_chunk[sel])
                index_offsets[int(ch_id)] = pos
                f.write(rec)
                pos += len(rec)
            chunk_indexes.append(
                ChunkIndex(
                    message_start_time=chunk.message_start_time,
                    message_end_time=chunk.message_end_time,
                    chunk_start_offset=chunk_start,
                    chunk_length=len(chunk_bytes),
                    message_index_offsets=index_offsets,
                    message_index_length=pos - index_start,
                    compression="zstd",
                    compressed_size=len(packed),
                    uncompressed_size=len(raw),
                )
            )
        metadata_indexes = []
        for name, values in (metadata or {}).items():
            Metadata(name=name, metadata=dict(values)).write(out)
            rec = out.end()
            metadata_indexes.append(MetadataIndex(offset=pos, length=len(rec), name=name))
            f.write(rec)
            pos += len(rec)
        DataEnd(0).write(out)
        rec = out.end()
        f.write(rec)
        pos += len(rec)

        summary_start = pos
        summary = RecordBuilder()
        offsets: list[Any] = []

        def group(opcode: int, records: Sequence[Any]) -> None:
            if not records:
                return
            first = summary.count
            for r in records:
                r.write(summary)
            offsets.append(SummaryOffset(opcode, summary_start + first, summary.count - first))

        counts = np.bincount(cid, minlength=len(chans) + 1)
        stats = Statistics(
            attachment_count=0,
            channel_count=len(chans),
            channel_message_counts={c.id: int(counts[c.id]) for c in chans},
            chunk_count=len(chunk_indexes),
            message_count=n,
            metadata_count=len(metadata_indexes),
            message_start_time=int(t.min()) if n else 0,
            message_end_time=int(t.max()) if n else 0,
            schema_count=len(schemas),
        )
        group(0x03, schemas)
        group(0x04, chans)
        group(0x0B, [stats])
        group(0x08, chunk_indexes)
        group(0x0D, metadata_indexes)
        offset_start = summary_start + summary.count
        for o in offsets:
            o.write(summary)
        summary_bytes = summary.end()
        crc = zlib.crc32(summary_bytes)
        crc = zlib.crc32(struct.pack("<BQQQ", 0x02, 20, summary_start, offset_start), crc)
        f.write(summary_bytes)
        Footer(
            summary_start=summary_start, summary_offset_start=offset_start, summary_crc=crc
        ).write(out)
        f.write(out.end())
        f.write(_MAGIC)
