"""The MCAP writer (the mcap package's Writer fed from message arrays): what the mcap reader and
the rosbags reader read back, chunk by chunk."""

from __future__ import annotations

import numpy as np
import pytest

from morphomove.record import mcap_writer
from morphomove.record import topics as tp
from morphomove.record.bag import write_bag
from morphomove.record.cdr_messages import string_message, tf_template
from morphomove.record.mcap_writer import ChannelSpec, MessageBlock, write_mcap
from morphomove.record.messages import Messages

from .conftest import read_mcap, read_rosbags


def _channels(n: int) -> list[ChannelSpec]:
    return [ChannelSpec(f"/c{k}", "raw", "", b"", "bytes") for k in range(n)]


def test_messages_come_back_in_time_order_over_many_chunks(tmp_path, monkeypatch) -> None:
    from mcap.reader import make_reader

    monkeypatch.setattr(mcap_writer, "CHUNK_BYTES", 4096)  # many chunks
    rng = np.random.default_rng(0)
    fixed = MessageBlock.rows(np.arange(0, 3000, 3), rng.integers(0, 255, (1000, 40), np.uint8))
    varied = MessageBlock.of(
        [(int(t), bytes([k % 251]) * (k % 97)) for k, t in enumerate(range(1, 3000, 7))]
    )
    path = tmp_path / "x.mcap"
    write_mcap(path, _channels(2), [fixed, varied], {"rosbag2": {"serialized_metadata": "m"}})
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        assert summary is not None and summary.statistics is not None
        assert summary.statistics.chunk_count > 10
        assert summary.statistics.channel_message_counts == {1: 1000, 2: len(varied)}
        got = [(c.topic, m.log_time, m.data) for _, c, m in reader.iter_messages()]
        meta = list(reader.iter_metadata())
    times = [t for _, t, _ in got]
    assert times == sorted(times) and len(got) == 1000 + len(varied)
    want = {("/c0", int(t), fixed.message(i)) for i, t in enumerate(fixed.t_ns)}
    want |= {("/c1", int(t), varied.message(i)) for i, t in enumerate(varied.t_ns)}
    assert set(got) == want
    assert meta[0].name == "rosbag2" and meta[0].metadata == {"serialized_metadata": "m"}


def test_equal_times_keep_channel_then_block_order(tmp_path) -> None:
    from mcap.reader import make_reader

    a = MessageBlock.of([(5, b"a0"), (5, b"a1")])
    b = MessageBlock.of([(5, b"b0"), (4, b"b1")])
    path = tmp_path / "y.mcap"
    write_mcap(path, _channels(2), [a, MessageBlock.concat([b])])
    with open(path, "rb") as f:
        got = [m.data for _, _, m in make_reader(f).iter_messages(log_time_order=False)]
    assert got == [b"b1", b"a0", b"a1", b"b0"]


def test_concat_sorts_stably_by_time() -> None:
    one = MessageBlock.of([(3, b"x"), (9, b"yy")])
    two = MessageBlock.of([(3, b"zzz"), (1, b"w")])
    both = MessageBlock.concat([one, two])
    assert both.t_ns.tolist() == [1, 3, 3, 9]
    assert [both.message(i) for i in range(4)] == [b"w", b"x", b"zzz", b"yy"]


def test_an_existing_file_is_not_overwritten(tmp_path) -> None:
    path = tmp_path / "z.mcap"
    path.write_bytes(b"keep")
    with pytest.raises(FileExistsError):
        write_mcap(path, _channels(1), [MessageBlock.of([(1, b"a")])])
    assert path.read_bytes() == b"keep"


def test_a_bag_of_template_rows_and_single_messages_reads_back(tmp_path) -> None:
    msgs = Messages()
    t = np.arange(5, dtype=np.int64) * 10**8
    values = np.tile([1.0, 2.0, 3.0, 0.0, 0.0, 0.0, 1.0], (5, 1))
    msgs.add_rows(tp.TF, t, tf_template([("world", "base")]).render(values, t))
    msgs.add(tp.MODE, 2 * 10**8, string_message("fly"))
    msgs.add(tp.MODE, 0, string_message("walk"))
    write_bag(tmp_path / "b", msgs)
    topics, types, span = read_rosbags(tmp_path / "b")
    assert types == {"/tf": tp.TF.msgtype, "/mode": tp.MODE.msgtype}
    assert [m.data for _, m in topics["/mode"]] == ["walk", "fly"]  # in time order
    assert [m.transforms[0].transform.translation.z for _, m in topics["/tf"]] == [3.0] * 5
    assert span == (0, 4 * 10**8 + 1)  # rosbags' end time is exclusive
    counts, schemas, _ = read_mcap(tmp_path / "b")
    assert counts == {"/tf": 5, "/mode": 2} and schemas["/mode"] == "std_msgs/msg/String"


def test_a_written_bag_has_the_summary_and_indexes_the_mcap_reader_seeks_by(tmp_path) -> None:
    from mcap.reader import SeekingReader, make_reader

    msgs = Messages()
    t = np.arange(300, dtype=np.int64) * 10**7
    values = np.tile([1.0, 2.0, 3.0, 0.0, 0.0, 0.0, 1.0], (300, 1))
    msgs.add_rows(tp.TF, t, tf_template([("world", "base")]).render(values, t))
    for k, mode in enumerate(["walk", "fly", "walk"]):
        msgs.add(tp.MODE, k * 10**9, string_message(mode))
    write_bag(tmp_path / "s", msgs)
    with open(tmp_path / "s" / "s.mcap", "rb") as f:
        reader = make_reader(f)
        assert isinstance(reader, SeekingReader)  # a file: the reader seeks by the summary
        summary = reader.get_summary()
        assert summary is not None and summary.statistics is not None
        stats = summary.statistics
        topics = {c.id: c.topic for c in summary.channels.values()}
        assert topics == {1: "/tf", 2: "/mode"}
        assert stats.message_count == 303 and stats.channel_message_counts == {1: 300, 2: 3}
        assert {s.name for s in summary.schemas.values()} == {tp.TF.msgtype, tp.MODE.msgtype}
        assert summary.chunk_indexes and all(
            c.compression == "zstd" and c.message_index_offsets for c in summary.chunk_indexes
        )
        assert [m.name for m in summary.metadata_indexes] == ["rosbag2"]
        assert (stats.message_start_time, stats.message_end_time) == (0, 299 * 10**7)
        late = list(reader.iter_messages(topics=["/mode"], starting_at=10**9))
        assert [m.log_time for _, _, m in late] == [10**9, 2 * 10**9]
