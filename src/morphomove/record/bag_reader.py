"""Reading the messages of a few topics from any ROS 2 bag: a rosbag2 directory (MCAP or
sqlite3 storage, read with rosbags' ``AnyReader``), or a bare ``.mcap`` file (read with the
``mcap`` package's reader, the messages decoded by rosbags' typestore).

The bag may be the real robot's (``ros2 bag record`` on the lab's graph) or a recording of
MorphoMove's (:mod:`morphomove.record.bag`); the reader takes the message definitions the bag
carries and falls back to the ROS 2 Humble typestore
(:func:`~morphomove.record.cdr_messages.typestore`) for types without one. Every problem of
the input (a missing path, a file that is not a bag, a bag the reader cannot open) is a
:class:`~morphomove.errors.ScenarioError` naming ``BAG``.
"""

from __future__ import annotations

import os
from collections.abc import Collection
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from morphomove.errors import MissingExtraError, ScenarioError
from morphomove.record.cdr_messages import typestore

BAG_KEY = "BAG"
"""The argument a bad bag is reported on."""


@dataclass(frozen=True)
class BagMessages:
    """The messages of the asked-for topics of one bag.

    Attributes
    ----------
    path : the bag as given
    storage : ``mcap`` or ``sqlite3``
    types : every topic of the bag and its message type (``pkg/msg/Name``)
    messages : ``{topic: [(log time [ns], decoded message), ...]}`` in time order, for the
        asked-for topics the bag has
    custom : the bag's ``custom_data`` (``metadata.yaml``; empty when it has none)
    """

    path: Path
    storage: str
    types: dict[str, str]
    messages: dict[str, list[tuple[int, Any]]] = field(default_factory=dict)
    custom: dict[str, str] = field(default_factory=dict)

    def has(self, topic: str) -> bool:
        """The bag holds at least one message on ``topic`` (among the asked-for topics)."""
        return bool(self.messages.get(topic))


def require_reader() -> None:
    """Raise :class:`~morphomove.errors.MissingExtraError` (exit 2, the pip command) when the
    ``record`` extra (rosbags, mcap) is not installed."""
    try:
        import mcap.reader  # noqa: F401
        import rosbags.highlevel  # noqa: F401
    except ImportError:
        raise MissingExtraError("morphomove validate", "record") from None


def read_bag(path: str | os.PathLike[str], topics: Collection[str]) -> BagMessages:
    """The messages of ``topics`` in the bag at ``path`` (module docstring).

    ``path`` is a rosbag2 directory (its ``metadata.yaml``), a ``.mcap`` or ``.db3`` file inside
    one (its directory is read), or a bare ``.mcap`` file.

    Raises
    ------
    ScenarioError
        (exit 2, key ``BAG``) the path does not exist, or is not a bag the readers can open.
    MissingExtraError
        (exit 2) rosbags or mcap is not installed.
    """
    require_reader()
    given = Path(os.fspath(path))
    if not given.exists():
        raise ScenarioError(f"{str(given)!r} does not exist", BAG_KEY)
    folder = given if given.is_dir() else given.parent
    if (folder / "metadata.yaml").is_file():
        return _read_rosbag2(given, folder, topics)
    if given.is_file() and given.suffix == ".mcap":
        return _read_mcap_file(given, topics)
    raise ScenarioError(
        f"{str(given)!r} is not a ROS 2 bag (no metadata.yaml beside it, and not a .mcap file)",
        BAG_KEY,
    )


def _read_rosbag2(given: Path, folder: Path, topics: Collection[str]) -> BagMessages:
    """A rosbag2 directory through ``AnyReader``."""
    from rosbags.highlevel import AnyReader

    try:
        with AnyReader([folder], default_typestore=typestore()) as reader:
            types = {c.topic: c.msgtype for c in reader.connections}
            wanted = [c for c in reader.connections if c.topic in set(topics)]
            out: dict[str, list[tuple[int, Any]]] = {}
            for conn, t_ns, raw in reader.messages(connections=wanted) if wanted else ():
                out.setdefault(conn.topic, []).append(
                    (int(t_ns), reader.deserialize(raw, conn.msgtype))
                )
            storage = _storage(folder)
            custom = _rosbag2_custom(reader.readers[0])
    except ScenarioError:
        raise
    except Exception as exc:  # rosbags' reader errors, a corrupt file, a bad YAML
        raise ScenarioError(f"cannot read the bag {str(given)!r}: {exc}", BAG_KEY) from None
    return BagMessages(given, storage, types, out, custom)


def _rosbag2_custom(reader: Any) -> dict[str, str]:
    """The ``custom_data`` of a rosbags rosbag2 reader's ``metadata.yaml`` (empty: none)."""
    meta = getattr(getattr(reader, "storage", None), "metadata", None)
    custom = getattr(meta, "custom", None) or {}
    return {str(k): str(v) for k, v in custom.items()}


def _storage(folder: Path) -> str:
    """``mcap`` or ``sqlite3`` from the files of a rosbag2 directory."""
    return "sqlite3" if any(folder.glob("*.db3")) else "mcap"


def _read_mcap_file(given: Path, topics: Collection[str]) -> BagMessages:
    """A bare MCAP file through the ``mcap`` reader; CDR decoded by the rosbags typestore, the
    file's own ``ros2msg`` schemas registered first."""
    from mcap.reader import make_reader

    store = _file_typestore()
    out: dict[str, list[tuple[int, Any]]] = {}
    try:
        with open(given, "rb") as f:
            reader = make_reader(f)
            summary = reader.get_summary()
            channels = summary.channels.values() if summary is not None else ()
            schemas = summary.schemas if summary is not None else {}
            types = {c.topic: schemas[c.schema_id].name for c in channels if c.schema_id in schemas}
            _register_schemas(store, schemas.values())
            for schema, channel, message in reader.iter_messages(topics=list(topics)):
                if schema is None or channel.message_encoding != "cdr":
                    continue
                msg = store.deserialize_cdr(message.data, schema.name)
                out.setdefault(channel.topic, []).append((int(message.log_time), msg))
            custom = _mcap_custom(reader)
    except Exception as exc:  # not an MCAP file, truncated, an undecodable message
        raise ScenarioError(f"cannot read the bag {str(given)!r}: {exc}", BAG_KEY) from None
    for msgs in out.values():
        msgs.sort(key=lambda m: m[0])
    return BagMessages(given, "mcap", types, out, custom)


def _file_typestore() -> Any:
    """A fresh typestore of ROS 2 Humble (schemas of a file may be added to it)."""
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS2_HUMBLE)


def _register_schemas(store: Any, schemas: Any) -> None:
    """Add the ``ros2msg`` schemas the typestore lacks."""
    from rosbags.typesys import get_types_from_msg

    for schema in schemas:
        if schema.encoding != "ros2msg" or schema.name in store.fielddefs:
            continue
        try:
            store.register(get_types_from_msg(schema.data.decode(), schema.name))
        except Exception:  # a schema with dependencies: its messages are skipped
            continue


def _mcap_custom(reader: Any) -> dict[str, str]:
    """The ``custom_data`` of the rosbag2 metadata record an MCAP file of a bag carries."""
    import yaml

    for record in reader.iter_metadata():
        if record.name != "rosbag2" or "serialized_metadata" not in record.metadata:
            continue
        doc: Any = yaml.safe_load(record.metadata["serialized_metadata"]) or {}
        info: Any = doc.get("rosbag2_bagfile_information", doc) if isinstance(doc, dict) else {}
        return {str(k): str(v) for k, v in (info.get("custom_data") or {}).items()}
    return {}
