"""The hand-written MCAP writer the recorder used before it wrote through ``mcap.writer.Writer``:
kept here only as the benchmark's peer (``bench_record.py``, row ``mcap-write``).

It lays out the file itself: every message of every channel ordered by time with numpy, the
message records of each chunk joined as one byte string (their fixed 31-byte headers from a
packed numpy record array), each chunk compressed with zstd at :data:`ZSTD_LEVEL`, and the
framing (header, schemas, channels, chunks, message and chunk indexes, metadata, statistics,
summary offsets, footer) written with the ``mcap`` package's record classes, following the
MCAP specification (https://mcap.dev/spec). It takes the same arguments as
:func:`morphomove.record.mcap_writer.write_mcap` and writes the same messages in the same order.
"""

from __future__ import annotations

import os
import struct
import zlib
from collections.abc import Sequence
from dataclasses import dataclass
from typing import IO, Any

import numpy as np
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
from numpy.typing import NDArray

from morphomove.record.blocks import MessageBlock, block_starts, cat
from morphomove.record.mcap_writer import CHUNK_BYTES, ChannelSpec

ZSTD_LEVEL = 1
"""zstd level of the chunks (the library writer uses zstandard's default level)."""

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
class _Layout:
    """Every message in file order: time, channel id, payload start and size in ``data``, the
    packed record headers, each record's offset in the data records, the chunk bounds."""

    t: NDArray[np.int64]
    cid: NDArray[np.int64]
    start: NDArray[np.int64]
    size: NDArray[np.int64]
    headers: NDArray[Any]
    data: NDArray[np.uint8]
    record_at: NDArray[np.int64]
    bounds: NDArray[np.int64]


def _layout(blocks: Sequence[MessageBlock]) -> _Layout:
    """The messages of ``blocks`` ordered by time, channel, place in block; cut into chunks of
    about :data:`CHUNK_BYTES`."""
    n_per = np.array([len(b) for b in blocks], dtype=np.int64)
    t = cat([b.t_ns for b in blocks], np.int64)
    cid = np.repeat(np.arange(1, len(blocks) + 1, dtype=np.int64), n_per)
    place = cat([np.arange(k) for k in n_per], np.int64)
    size = cat([np.diff(b.offsets) for b in blocks], np.int64)
    start = cat(block_starts(blocks), np.int64)
    order = np.lexsort((place, cid, t))
    t, cid, size, start = t[order], cid[order], size[order], start[order]
    n = len(t)
    headers = np.zeros(n, dtype=_MESSAGE_HEADER)
    headers["opcode"] = _OP_MESSAGE
    headers["length"] = _AFTER_LENGTH + size
    headers["channel"] = cid
    headers["log_time"] = t
    headers["publish_time"] = t
    record_at = np.concatenate([[0], np.cumsum(_HEADER_BYTES + size)]).astype(np.int64)
    chunk_of = record_at[:-1] // CHUNK_BYTES
    cuts = np.flatnonzero(np.diff(chunk_of)) + 1
    bounds = np.concatenate([[0], cuts, [n]]).astype(np.int64) if n else np.zeros(1, np.int64)
    data = cat([b.data for b in blocks], np.uint8)
    return _Layout(t, cid, start, size, headers, data, record_at, bounds)


def _record(opcode: int, body: bytes) -> bytes:
    return struct.pack("<BQ", opcode, len(body)) + body


def _message_index(channel_id: int, times: NDArray[np.int64], offsets: NDArray[np.int64]) -> bytes:
    pairs = np.column_stack([times, offsets]).astype("<u8").tobytes()
    return _record(_OP_MESSAGE_INDEX, struct.pack("<HI", channel_id, len(pairs)) + pairs)


def _schemas_and_channels(channels: Sequence[ChannelSpec]) -> tuple[list[Schema], list[Channel]]:
    """One schema per distinct schema name (ids from 1), channel ``c`` with id ``c + 1``."""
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
    return schemas, chans


def _write_chunk(
    f: IO[bytes], pos: int, k: int, lay: _Layout, lead: bytes, compressor: Any
) -> tuple[ChunkIndex, int]:
    """Chunk ``k`` (``lead``: records before its messages) and its message indexes at ``pos``;
    its chunk index and the position after it."""
    a, b = int(lay.bounds[k]), int(lay.bounds[k + 1])
    head = memoryview(lay.headers.view(np.uint8))  # type: ignore[arg-type]
    payload = memoryview(lay.data)  # type: ignore[arg-type]
    parts: list[bytes | memoryview] = [lead]
    for i, at, n_bytes in zip(
        range(a, b), lay.start[a:b].tolist(), lay.size[a:b].tolist(), strict=True
    ):
        parts.append(head[i * _HEADER_BYTES : (i + 1) * _HEADER_BYTES])
        parts.append(payload[at : at + n_bytes])
    raw = b"".join(parts)
    packed = compressor.compress(raw)
    chunk = Chunk(
        compression="zstd",
        data=packed,
        message_start_time=int(lay.t[a:b].min()),
        message_end_time=int(lay.t[a:b].max()),
        uncompressed_crc=zlib.crc32(raw),
        uncompressed_size=len(raw),
    )
    out = RecordBuilder()
    chunk.write(out)
    chunk_bytes = out.end()
    chunk_start = pos
    f.write(chunk_bytes)
    pos += len(chunk_bytes)
    in_chunk = lay.record_at[a:b] - lay.record_at[a] + len(lead)
    index_offsets: dict[int, int] = {}
    index_start = pos
    for ch_id in np.unique(lay.cid[a:b]):
        sel = lay.cid[a:b] == ch_id
        rec = _message_index(int(ch_id), lay.t[a:b][sel], in_chunk[sel])
        index_offsets[int(ch_id)] = pos
        f.write(rec)
        pos += len(rec)
    index = ChunkIndex(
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
    return index, pos


def _write_summary(
    f: IO[bytes],
    summary_start: int,
    groups: Sequence[tuple[int, Sequence[Any]]],
) -> None:
    """The summary at ``summary_start``: each ``(opcode, records)`` group, their summary
    offsets, the footer (with the summary's CRC) and the closing magic."""
    summary = RecordBuilder()
    offsets: list[SummaryOffset] = []
    for opcode, records in groups:
        if not records:
            continue
        first = summary.count
        for r in records:
            r.write(summary)
        offsets.append(SummaryOffset(opcode, summary_start + first, summary.count - first))
    offset_start = summary_start + summary.count
    for o in offsets:
        o.write(summary)
    summary_bytes = summary.end()
    crc = zlib.crc32(summary_bytes)
    crc = zlib.crc32(struct.pack("<BQQQ", 0x02, 20, summary_start, offset_start), crc)
    f.write(summary_bytes)
    out = RecordBuilder()
    Footer(summary_start=summary_start, summary_offset_start=offset_start, summary_crc=crc).write(
        out
    )
    f.write(out.end())
    f.write(_MAGIC)


def write_mcap_by_hand(
    path: str | os.PathLike[str],
    channels: Sequence[ChannelSpec],
    blocks: Sequence[MessageBlock],
    metadata: dict[str, dict[str, str]] | None = None,
    profile: str = "ros2",
    library: str = "morphomove",
) -> None:
    """Write a new MCAP file at ``path`` as :func:`~morphomove.record.mcap_writer.write_mcap`
    does, the layout by hand: the schemas and channels at the start of the first chunk and
    again in the summary, metadata records after the chunks.

    Raises
    ------
    FileExistsError
        When ``path`` exists (the file is created exclusively).
    """
    if len(channels) != len(blocks):
        raise ValueError(f"{len(channels)} channels but {len(blocks)} message blocks")
    schemas, chans = _schemas_and_channels(channels)
    lay = _layout(blocks)
    out = RecordBuilder()
    for s in schemas:
        s.write(out)
    for c in chans:
        c.write(out)
    prefix = out.end()
    compressor = zstandard.ZstdCompressor(level=ZSTD_LEVEL)
    chunk_indexes: list[ChunkIndex] = []
    with open(path, "xb") as f:
        f.write(_MAGIC)
        Header(profile, library).write(out)
        f.write(out.end())
        pos = f.tell()
        for k in range(len(lay.bounds) - 1):
            index, pos = _write_chunk(f, pos, k, lay, prefix if k == 0 else b"", compressor)
            chunk_indexes.append(index)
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
        n = len(lay.t)
        counts = np.bincount(lay.cid, minlength=len(chans) + 1)
        stats = Statistics(
            attachment_count=0,
            channel_count=len(chans),
            channel_message_counts={c.id: int(counts[c.id]) for c in chans},
            chunk_count=len(chunk_indexes),
            message_count=n,
            metadata_count=len(metadata_indexes),
            message_start_time=int(lay.t.min()) if n else 0,
            message_end_time=int(lay.t.max()) if n else 0,
            schema_count=len(schemas),
        )
        groups = [(0x03, schemas), (0x04, chans), (0x0B, [stats]), (0x08, chunk_indexes)]
        _write_summary(f, pos, [*groups, (0x0D, metadata_indexes)])
