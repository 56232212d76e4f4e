"""Writing a rosbag2 directory (MCAP storage, zstd chunks, ``metadata.yaml``) whole or not at
all.

:func:`write_bag` writes :class:`~morphomove.record.messages.Messages` as a rosbag2 directory
of version 8 (no ROS installation needed): the MCAP file by
:func:`~morphomove.record.mcap_writer.write_mcap` (every topic's messages as arrays, handed
in global time order to the ``mcap`` package's writer), the message definitions and type
hashes from the rosbags typestore, and ``metadata.yaml`` as rosbag2 writes it (the files
``ros2 bag info`` and the rosbags reader read), the latched topics offered with
transient-local durability (so ``ros2 bag play`` and Foxglove give them to late subscribers).

A bag is a directory, so the CLI's file contract (:class:`morphomove.io.Outputs`: render into a
temporary beside the target, rename when every output is complete) is kept by
:class:`StagedBag`: the bag is written into a temporary directory beside the target (as
``.<name>.XXXXXXXX/<name>``, so the ``.mcap`` inside and ``metadata.yaml`` already carry the
final name), renamed onto the target on :meth:`StagedBag.commit`, removed on
:meth:`StagedBag.discard` (an error or an interrupt; SIGINT and SIGTERM are held while the
temporary is created, renamed or removed). A bag never replaces an existing path, as
``ros2 bag record`` refuses to.
"""

from __future__ import annotations

import functools
import json
import os
import shutil
import tempfile
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any, Literal

from morphomove.errors import MissingExtraError, OutputError, ScenarioError
from morphomove.io import NAME_MAX_BYTES, TEMP_NAME_EXTRA_BYTES, hold_signals
from morphomove.record import topics as tp
from morphomove.record.blocks import MessageBlock
from morphomove.record.cdr_messages import typestore
from morphomove.record.mcap_writer import ChannelSpec, write_mcap
from morphomove.record.messages import Messages

ROSBAG2_VERSION: Literal[8] = 8
"""``metadata.yaml`` version written: rosbags writes 8 or 9; 8 is read by more rosbag2
releases."""


def record_path_problem(path: str | os.PathLike[str]) -> str | None:
    """Why a bag cannot be written at ``path``, or ``None`` when it can: the path is empty,
    exists already (a bag is never written over anything), has a name too long for its
    temporary, or its folder is missing or read-only."""
    text = os.fspath(path)
    if not text:
        return "the path is empty"
    target = Path(os.path.abspath(text))
    if os.path.lexists(target):
        return "it exists already (a recording is a new directory; remove it or pick another name)"
    limit = NAME_MAX_BYTES - TEMP_NAME_EXTRA_BYTES
    if len(os.fsencode(target.name)) > limit:
        return f"its name is longer than {limit} bytes"
    folder = target.parent
    if not folder.is_dir():
        return f"folder {str(folder)!r} does not exist (output folders are not created)"
    if not os.access(folder, os.W_OK | os.X_OK):
        return f"folder {str(folder)!r} is not writable"
    return None


def check_record_path(path: str, others: Mapping[str, str | None] | None = None) -> None:
    """Check ``--record PATH`` before any work (as :func:`morphomove.cli.check_output_paths`
    checks the files).

    Raises
    ------
    ScenarioError
        (exit 2) naming ``--record``: a problem of :func:`record_path_problem`, or the path of
        another output (``others``: ``{"--json": path or None, ...}``).
    MissingExtraError
        (exit 2, with the pip command) when ``rosbags``, ``mcap`` or ``zstandard`` (the
        ``record`` extra) is not installed.
    """
    problem = record_path_problem(path)
    if problem is not None:
        raise ScenarioError(f"cannot write {path!r}: {problem}", "--record")
    real = os.path.realpath(path)
    for option, other in (others or {}).items():
        if other is not None and os.path.realpath(other) == real:
            raise ScenarioError(f"{path!r} is also the {option} output", "--record")
    try:
        import mcap  # noqa: F401
        import rosbags  # noqa: F401
        import zstandard  # noqa: F401
    except ImportError:
        raise MissingExtraError("--record", "record") from None


def _qos_yaml(latched: bool) -> str:
    """The ``offered_qos_profiles`` of a topic as rosbag2 metadata version 8 holds them (a YAML
    list in a string): keep-last (1 message latched, else 10), reliable, transient-local when
    latched else volatile, automatic liveliness, no deadline, lifespan nor lease (the values
    of ``rmw_qos_*_policy_t``: history 1, reliability 1, durability 1 / 2, liveliness 1)."""
    return (
        "- avoid_ros_namespace_conventions: false\n"
        "  deadline:\n    nsec: 0\n    sec: 0\n"
        f"  depth: {1 if latched else 10}\n"
        f"  durability: {1 if latched else 2}\n"
        "  history: 1\n"
        "  lifespan:\n    nsec: 0\n    sec: 0\n"
        "  liveliness: 1\n"
        "  liveliness_lease_duration:\n    nsec: 0\n    sec: 0\n"
        "  reliability: 1"
    )


@functools.cache
def _schema(msgtype: str) -> tuple[str, str]:
    """``(message definition, RIHS01 type hash)`` of ``msgtype`` from the typestore."""
    store = typestore()
    msgdef, _ = store.generate_msgdef(msgtype, ros_version=2)
    return msgdef, store.hash_rihs01(msgtype)


def _yaml(value: Any, indent: int = 0) -> list[str]:
    """Block-style YAML lines of nested dicts, lists and scalars (strings double-quoted, as
    JSON writes them, which YAML reads)."""
    pad = " " * indent
    if isinstance(value, dict):
        lines = []
        for key, item in value.items():
            if isinstance(item, dict | list) and item:
                lines += [f"{pad}{key}:", *_yaml(item, indent + 2)]
            else:
                lines.append(f"{pad}{key}: {_scalar(item)}")
        return lines
    lines = []
    for item in value:
        if not isinstance(item, dict | list):
            lines.append(f"{pad}- {_scalar(item)}")
            continue
        inner = _yaml(item, indent + 2)
        lines.append(f"{pad}- {inner[0].lstrip()}")
        lines += inner[1:]
    return lines


def _scalar(value: Any) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, dict | list):
        return "{}" if isinstance(value, dict) else "[]"
    return json.dumps(str(value))


def bag_metadata(
    name: str,
    topics: Sequence[tuple[tp.Topic, int]],
    start_ns: int,
    end_ns: int,
    custom: Mapping[str, str] | None = None,
) -> dict[str, Any]:
    """``metadata.yaml``'s ``rosbag2_bagfile_information`` (version :data:`ROSBAG2_VERSION`) of
    a bag whose one file is ``name.mcap``, with ``(topic, message count)`` of its topics and
    its ``custom_data`` (string keys and values; ``None``: none)."""
    duration = {"nanoseconds": max(0, end_ns - start_ns)}
    start = {"nanoseconds_since_epoch": start_ns}
    count = sum(n for _, n in topics)
    return {
        "version": ROSBAG2_VERSION,
        "storage_identifier": "mcap",
        "relative_file_paths": [f"{name}.mcap"],
        "duration": duration,
        "starting_time": start,
        "message_count": count,
        "topics_with_message_count": [
            {
                "topic_metadata": {
                    "name": topic.name,
                    "type": topic.msgtype,
                    "serialization_format": "cdr",
                    "offered_qos_profiles": _qos_yaml(topic.latched),
                    "type_description_hash": _schema(topic.msgtype)[1],
                },
                "message_count": n,
            }
            for topic, n in topics
        ],
        "compression_format": "",
        "compression_mode": "",
        "files": [
            {
                "path": f"{name}.mcap",
                "starting_time": start,
                "duration": duration,
                "message_count": count,
            }
        ],
        "custom_data": dict(custom) if custom else None,
        "ros_distro": "humble",
    }


def bag_channels(
    messages: Messages,
) -> tuple[list[ChannelSpec], list[MessageBlock], list[tuple[tp.Topic, int]]]:
    """The MCAP channels of ``messages``, their message blocks and ``(topic, message count)``:
    the topics of :data:`morphomove.record.topics.TOPICS` that have messages, in that order
    (channel ids 1, 2, ...), each with its ``ros2msg`` definition and its QoS profile."""
    channels, blocks, counts = [], [], []
    for topic in tp.TOPICS:
        block = messages.topic(topic.name)
        if block is None or not len(block):
            continue
        msgdef, _ = _schema(topic.msgtype)
        channels.append(
            ChannelSpec(
                topic.name,
                topic.msgtype,
                "ros2msg",
                msgdef.encode(),
                "cdr",
                {"offered_qos_profiles": _qos_yaml(topic.latched)},
            )
        )
        blocks.append(block)
        counts.append((topic, len(block)))
    return channels, blocks, counts


def write_bag(path: str | os.PathLike[str], messages: Messages) -> None:
    """Write ``messages`` as a new rosbag2 directory at ``path`` (MCAP, zstd chunks).

    The channels are :func:`bag_channels`'; messages of all topics interleaved in time order
    (:func:`~morphomove.record.mcap_writer.write_mcap`). ``metadata.yaml`` is written last, as
    rosbag2 and rosbags do, and the MCAP file carries the same text in its ``rosbag2``
    metadata record.
    """
    folder = Path(path)
    folder.mkdir()
    channels, blocks, counts = bag_channels(messages)
    times = [b.t_ns for b in blocks if len(b)]
    start = int(min(t.min() for t in times)) if times else 0
    end = int(max(t.max() for t in times)) if times else 0
    info = bag_metadata(folder.name, counts, start, end, messages.custom)
    text = "\n".join(_yaml(info))
    write_mcap(
        folder / f"{folder.name}.mcap",
        channels,
        blocks,
        {"rosbag2": {"serialized_metadata": text}},
    )
    meta = "\n".join(_yaml({"rosbag2_bagfile_information": info})) + "\n"
    (folder / "metadata.yaml").write_text(meta, encoding="utf-8")


class StagedBag:
    """A bag rendered into a temporary directory beside ``target`` (module docstring).

    Use :meth:`render` once, then :meth:`commit` or :meth:`discard` (safe to call after a
    commit: it then does nothing).
    """

    def __init__(self, target: str | os.PathLike[str]) -> None:
        self.target = Path(os.path.abspath(os.fspath(target)))
        self.tmpdir: Path | None = None

    @property
    def staged(self) -> Path | None:
        """The bag inside the temporary directory (``None`` before :meth:`render`)."""
        return None if self.tmpdir is None else self.tmpdir / self.target.name

    def render(self, writer: Callable[[Path], None]) -> None:
        """Create the temporary directory and call ``writer(bag_path)`` into it.

        Raises
        ------
        OutputError
            When the operating system refuses (the temporary is removed).
        """
        with hold_signals():  # the temporary is recorded before any interrupt
            self.tmpdir = Path(
                tempfile.mkdtemp(prefix=f".{self.target.name}.", dir=self.target.parent)
            )
        try:
            writer(self.tmpdir / self.target.name)
        except OSError as exc:
            self.discard()
            raise OutputError(f"cannot write {str(self.target)!r}: {exc.strerror or exc}") from exc
        except BaseException:
            self.discard()
            raise

    def commit(self) -> Path:
        """Rename the bag onto the target; remove the temporary directory.

        Raises
        ------
        OutputError
            When the target appeared meanwhile or the rename fails (the temporary is removed).
        """
        staged = self.staged
        if staged is None:
            raise RuntimeError("nothing rendered")
        with hold_signals():
            try:
                if os.path.lexists(self.target):
                    raise FileExistsError(17, "it exists already")
                os.rename(staged, self.target)
            except OSError as exc:
                self.discard()
                raise OutputError(
                    f"cannot write {str(self.target)!r}: {exc.strerror or exc}"
                ) from exc
            tmp, self.tmpdir = self.tmpdir, None
            if tmp is not None:
                shutil.rmtree(tmp, ignore_errors=True)
        return self.target

    def discard(self) -> None:
        """Remove the temporary directory (nothing when none is left)."""
        with hold_signals():
            tmp, self.tmpdir = self.tmpdir, None
            if tmp is not None:
                shutil.rmtree(tmp, ignore_errors=True)


def write_bag_atomic(path: str | os.PathLike[str], messages: Messages) -> Path:
    """:func:`write_bag` into a :class:`StagedBag`, committed at once."""
    staged = StagedBag(path)
    staged.render(lambda p: write_bag(p, messages))
    return staged.commit()
