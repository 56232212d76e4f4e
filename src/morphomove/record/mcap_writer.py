"""Writing an MCAP file whole from message arrays, through the ``mcap`` package's writer.

:func:`write_mcap` takes each channel's messages as one
:class:`~morphomove.record.blocks.MessageBlock` (times and concatenated payloads, e.g. the rows
of a CDR template), orders the messages of all channels by time with numpy and hands them, in
that order, to :class:`mcap.writer.Writer`, which lays out the file as the MCAP specification
(https://mcap.dev/spec) has it: zstd chunks of about :data:`CHUNK_BYTES`, a message index per
channel and chunk, metadata records, and a summary (schemas, channels, statistics, chunk and
metadata indexes, summary offsets) that readers use to seek.
"""

from __future__ import annotations

import os
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field

import numpy as np

from morphomove.record.blocks import MessageBlock, block_starts, cat

__all__ = ["CHUNK_BYTES", "ChannelSpec", "MessageBlock", "interleave", "write_mcap"]

CHUNK_BYTES = 1 << 20
"""Uncompressed size after which a chunk is closed [bytes]: 1 MiB, the default of
``mcap.writer.Writer`` and the chunk size of rosbags' MCAP storage."""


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


def interleave(blocks: Sequence[MessageBlock]) -> Iterator[tuple[int, int, bytes]]:
    """``(channel id, time [ns], payload)`` of every message of ``blocks`` (channel id ``c + 1``
    for ``blocks[c]``) in time order; equal times in channel order, then in block order."""
    n_per = np.array([len(b) for b in blocks], dtype=np.int64)
    t = cat([b.t_ns for b in blocks], np.int64)
    cid = np.repeat(np.arange(1, len(blocks) + 1, dtype=np.int64), n_per)
    place = cat([np.arange(k) for k in n_per], np.int64)
    start = cat(block_starts(blocks), np.int64)
    end = start + cat([np.diff(b.offsets) for b in blocks], np.int64)
    order = np.lexsort((place, cid, t))
    raw = cat([b.data for b in blocks], np.uint8).tobytes()
    for c, t_k, a, b in zip(
        cid[order].tolist(),
        t[order].tolist(),
        start[order].tolist(),
        end[order].tolist(),
        strict=True,
    ):
        yield c, t_k, raw[a:b]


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

    Messages of all channels are written in time order (:func:`interleave`) by
    :class:`mcap.writer.Writer` in zstd chunks of about :data:`CHUNK_BYTES`, each message's
    log and publish time its block time; one schema per distinct ``schema_name``; ``metadata``
    becomes metadata records (``{name: {key: value}}``, rosbag2 stores its
    ``serialized_metadata`` so).

    Raises
    ------
    ValueError
        When ``channels`` and ``blocks`` differ in length.
    FileExistsError
        When ``path`` exists (the file is created exclusively).
    """
    from mcap.writer import CompressionType, Writer

    if len(channels) != len(blocks):
        raise ValueError(f"{len(channels)} channels but {len(blocks)} message blocks")
    with open(path, "xb") as f:
        writer = Writer(f, chunk_size=CHUNK_BYTES, compression=CompressionType.ZSTD)
        writer.start(profile, library)
        schema_ids: dict[str, int] = {}
        for ch in channels:
            if ch.schema_name not in schema_ids:
                schema_ids[ch.schema_name] = writer.register_schema(
                    ch.schema_name, ch.schema_encoding, ch.schema_data
                )
            writer.register_channel(
                ch.topic, ch.message_encoding, schema_ids[ch.schema_name], dict(ch.metadata)
            )
        add = writer.add_message
        for channel_id, t_ns, payload in interleave(blocks):
            add(channel_id, t_ns, payload, t_ns)
        for name, values in (metadata or {}).items():
            writer.add_metadata(name, dict(values))
        writer.finish()
