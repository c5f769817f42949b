"""rosbag2 bag directories in MCAP storage: a chunked, compressed, splittable writer and a
reader that survives a recorder killed mid-write.

Writing uses the reference MCAP library (``mcap``): messages are grouped in chunks of
``chunk_size`` bytes, each chunk compressed with zstd or lz4 (or not at all) and handed
to the operating system as soon as it is complete - so a recorder killed with SIGKILL
loses at most the chunk it was filling.  ``metadata.yaml`` is written when the bag opens
and rewritten at every split and at the end, so even a killed bag lists its files and
topics (message counts of a killed bag come from scanning it, as ``ros2 bag reindex``
does).  A bag may be split into several ``.mcap`` files by size and/or duration.

Each topic's channel is registered at its first message, with the QoS profiles its
publishers offer (``offered_qos_profiles``, what ``ros2 bag play`` re-creates), which the
caller supplies; the same profiles go into ``metadata.yaml``.

Reading (:func:`scan_bag`) walks the files record by record; a file that ends inside a
chunk (no footer: the recorder was killed) is read up to its last complete chunk and
flagged as truncated.  Nothing here imports rclpy.
"""
from __future__ import annotations

import os
import functools
import re
from dataclasses import dataclass, field
from pathlib import Path
from collections.abc import Callable, Iterator

import yaml

#: chunk compressions offered (MCAP names)
COMPRESSIONS = ('zstd', 'lz4', 'none')
#: rosbag2 metadata version written (Jazzy)
METADATA_VERSION = 9


@functools.lru_cache(maxsize=1)
def _typestore():
    """The Jazzy type store, built once: each one compiles its message codecs on first
    use (25 ms per message when a store was made per message: 1 MB/s of bag)."""
    from rosbags.typesys import Stores, get_typestore
    return get_typestore(Stores.ROS2_JAZZY)


class _WriteThrough:
    """File stream without a user-space buffer: what the MCAP writer writes (a whole chunk
    at a time) reaches the operating system at once and survives SIGKILL."""

    def __init__(self, path: Path):
        self._f = open(path, 'xb', buffering=0)
        self._pos = 0

    def write(self, data) -> int:
        view = memoryview(data)
        while view:
            n = self._f.write(view)
            view = view[n:]
        self._pos += len(data)
        return len(data)

    def tell(self) -> int:
        return self._pos

    def flush(self) -> None:
        pass

    def close(self) -> None:
        self._f.close()


@dataclass
class _Topic:
    name: str
    msgtype: str
    count: int = 0
    qos: list[dict] = field(default_factory=list)


class BagWriter:
    """Write CDR-serialised messages to a rosbag2 bag directory in MCAP storage.

    Parameters
    ----------
    path : bag directory to create (must not exist).
    topics : mapping topic name -> ROS message type ('std_msgs/msg/Float64MultiArray').
    compression : 'zstd', 'lz4' or 'none' (MCAP chunk compression).
    chunk_size : bytes of messages per chunk (before compression); a killed recorder
        loses at most one chunk.
    split_size : start a new file when the current one holds this many bytes (0: never).
    split_duration : start a new file when the current one spans this many seconds of
        receipt time (0: never).
    qos_of : callable topic -> list of offered QoS profiles (dicts in rosbag2's format,
        see :func:`qos_dict`), asked at a topic's first message; None: none recorded.
    """

    def __init__(self, path: str | os.PathLike, topics: dict[str, str], *,
                 compression: str = 'zstd', chunk_size: int = 1 << 20,
                 split_size: int = 0, split_duration: float = 0.0,
                 qos_of: Callable[[str], list[dict]] | None = None):
        if compression not in COMPRESSIONS:
            raise ValueError(f'compression {compression!r}; allowed: {", ".join(COMPRESSIONS)}')
        if chunk_size < 1024:
            raise ValueError(f'chunk_size {chunk_size}; allowed: >= 1024 bytes')
        if split_size < 0 or split_duration < 0:
            raise ValueError('split_size and split_duration must be >= 0 (0: no split)')
        self.path = Path(path)
        if self.path.exists():
            raise FileExistsError(f'{self.path} exists; a recording needs a new directory')
        self.compression = compression
        self.chunk_size = int(chunk_size)
        self.split_size = int(split_size)
        self.split_duration_ns = int(round(split_duration * 1e9))
        self._qos_of = qos_of
        self._store = _typestore()
        self.topics = {name: _Topic(name, msgtype) for name, msgtype in topics.items()}
        for t in self.topics.values():         # unknown types fail now, not at a message
            self._store.generate_msgdef(t.msgtype, ros_version=2)
        self.files: list[dict] = []            # path, start ns, end ns, message_count
        self._writer = None
        self._stream: _WriteThrough | None = None
        self._channels: dict[str, int] = {}
        self._schemas: dict[str, int] = {}
        self.path.mkdir(parents=True)
        self._open_file()

    # ------------------------------------------------------------------ files
    def _open_file(self) -> None:
        from mcap.writer import CompressionType, Writer
        name = f'{self.path.name}_{len(self.files)}.mcap'
        self._stream = _WriteThrough(self.path / name)
        kind = {'zstd': CompressionType.ZSTD, 'lz4': CompressionType.LZ4,
                'none': CompressionType.NONE}[self.compression]
        self._writer = Writer(self._stream, chunk_size=self.chunk_size, compression=kind)
        self._writer.start(profile='ros2', library='squeal_ros')
        self._channels, self._schemas = {}, {}
        self._in_file = self._in_flushed = 0        # message bytes added / already on disk
        self._flushed_at = self._stream.tell()
        self.files.append({'path': name, 'start': None, 'end': None, 'message_count': 0})
        self._write_metadata()

    def _close_file(self) -> None:
        if self._writer is None:
            return
        self._writer.add_metadata('rosbag2', {'serialized_metadata': yaml.safe_dump(
            self._metadata()['rosbag2_bagfile_information'], sort_keys=False)})
        self._writer.finish()
        self._stream.close()
        self._writer = self._stream = None

    def _channel(self, topic: _Topic) -> int:
        cid = self._channels.get(topic.name)
        if cid is not None:
            return cid
        if not topic.qos and self._qos_of is not None:
            topic.qos = list(self._qos_of(topic.name))
        sid = self._schemas.get(topic.msgtype)
        if sid is None:
            msgdef, _ = self._store.generate_msgdef(topic.msgtype, ros_version=2)
            sid = self._writer.register_schema(topic.msgtype, 'ros2msg', msgdef.encode())
            self._schemas[topic.msgtype] = sid
        cid = self._writer.register_channel(
            topic.name, 'cdr', sid,
            {'offered_qos_profiles': yaml.safe_dump(topic.qos, sort_keys=False)
             if topic.qos else ''})
        self._channels[topic.name] = cid
        self._write_metadata()
        return cid

    # ------------------------------------------------------------------ writing
    def write(self, topic: str, timestamp_ns: int, cdr: bytes) -> None:
        """Append one serialised message received at ``timestamp_ns`` (ns since epoch)."""
        ts = int(timestamp_ns)
        entry = self.topics[topic]
        if self._writer is None:
            raise ValueError(f'{self.path}: the bag is closed')
        current = self.files[-1]
        if current['message_count'] and (
                (self.split_size and self.file_size() >= self.split_size) or
                (self.split_duration_ns and ts - current['start'] >= self.split_duration_ns)):
            self._close_file()
            self._open_file()
        current = self.files[-1]
        self._writer.add_message(self._channel(entry), log_time=ts, data=cdr, publish_time=ts)
        self._in_file += len(cdr)
        if self._stream.tell() != self._flushed_at:          # a chunk went to disk
            self._flushed_at, self._in_flushed = self._stream.tell(), self._in_file
        current['start'] = ts if current['start'] is None else min(current['start'], ts)
        current['end'] = ts if current['end'] is None else max(current['end'], ts)
        current['message_count'] += 1
        entry.count += 1

    def file_size(self) -> int:
        """Bytes of the current file: on disk, plus the chunk being filled (uncompressed)."""
        return self._stream.tell() + self._in_file - self._in_flushed

    @property
    def counts(self) -> dict[str, int]:
        """Topic -> messages written."""
        return {name: t.count for name, t in self.topics.items()}

    def close(self) -> None:
        """Finish the current file (chunk, indexes, summary) and write metadata.yaml."""
        self._close_file()
        self._write_metadata()

    # ------------------------------------------------------------------ metadata
    def _metadata(self) -> dict:
        starts = [f['start'] for f in self.files if f['start'] is not None]
        ends = [f['end'] for f in self.files if f['end'] is not None]
        start = min(starts) if starts else 0
        duration = (max(ends) - start) if ends else 0
        return {'rosbag2_bagfile_information': {
            'version': METADATA_VERSION,
            'storage_identifier': 'mcap',
            'duration': {'nanoseconds': duration},
            'starting_time': {'nanoseconds_since_epoch': start},
            'message_count': sum(t.count for t in self.topics.values()),
            'topics_with_message_count': [
                {'topic_metadata': {'name': t.name, 'type': t.msgtype,
                                    'serialization_format': 'cdr',
                                    'offered_qos_profiles': t.qos,
                                    'type_description_hash': self._store.hash_rihs01(t.msgtype)},
                 'message_count': t.count}
                for t in self.topics.values()],
            'compression_format': '',     # chunk compression is inside the MCAP storage
            'compression_mode': '',
            'relative_file_paths': [f['path'] for f in self.files],
            'files': [{'path': f['path'],
                       'starting_time': {'nanoseconds_since_epoch': f['start'] or 0},
                       'duration': {'nanoseconds': (f['end'] or 0) - (f['start'] or 0)},
                       'message_count': f['message_count']} for f in self.files],
            'custom_data': {'mcap_chunk_compression': self.compression},
            'ros_distro': 'jazzy',
        }}

    def _write_metadata(self) -> None:
        tmp = self.path / 'metadata.yaml.tmp'
        tmp.write_text(yaml.safe_dump(self._metadata(), sort_keys=False), 'utf8')
        tmp.replace(self.path / 'metadata.yaml')

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def qos_dict(*, history: str, depth: int, reliability: str, durability: str,
             deadline_ns: int, lifespan_ns: int, liveliness: str,
             liveliness_lease_duration_ns: int) -> dict:
    """One offered QoS profile in rosbag2's metadata format (version 9)."""
    def t(ns: int) -> dict:
        return {'sec': int(ns) // 10**9, 'nsec': int(ns) % 10**9}
    return {'history': history, 'depth': int(depth), 'reliability': reliability,
            'durability': durability, 'deadline': t(deadline_ns), 'lifespan': t(lifespan_ns),
            'liveliness': liveliness,
            'liveliness_lease_duration': t(liveliness_lease_duration_ns),
            'avoid_ros_namespace_conventions': False}


# ---------------------------------------------------------------------- reading
@dataclass
class ScanReport:
    """What a scan found: per-topic counts and types, and the files that ended early."""

    counts: dict[str, int] = field(default_factory=dict)
    types: dict[str, str] = field(default_factory=dict)
    truncated: list[str] = field(default_factory=list)


def bag_files(path: str | os.PathLike) -> list[Path]:
    """The ``.mcap`` files of a bag directory (or the one file given), in recording order."""
    p = Path(path)
    if p.is_file():
        return [p]
    meta = p / 'metadata.yaml'
    if meta.exists():
        try:
            info = yaml.safe_load(meta.read_text('utf8'))['rosbag2_bagfile_information']
            files = [p / f for f in info.get('relative_file_paths') or []]
            if files and all(f.exists() for f in files):
                return files
        except (yaml.YAMLError, KeyError, TypeError):
            pass

    def index(f: Path):
        m = re.search(r'_(\d+)\.mcap$', f.name)
        return (int(m.group(1)) if m else -1, f.name)
    return sorted(p.glob('*.mcap'), key=index)


def scan_bag(path: str | os.PathLike, topic_filter: Callable[[str], bool] | None = None,
             report: ScanReport | None = None) -> Iterator[tuple[str, str, int, bytes]]:
    """(topic, type, receipt time ns, CDR bytes) of every message, in file order.

    A file without its footer (a killed recorder) yields the messages of its complete
    chunks and is listed in ``report.truncated``; a file that is not MCAP at all raises
    ValueError.
    """
    from mcap.exceptions import InvalidMagic
    from mcap.records import Channel, Message, Schema
    from mcap.stream_reader import StreamReader
    report = report if report is not None else ScanReport()
    files = bag_files(path)
    if not files:
        raise ValueError(f'{path}: no .mcap file; allowed: a rosbag2 bag directory (its '
                         'metadata.yaml and .mcap files) or an .mcap file')
    for f in files:
        channels: dict[int, tuple[str, str]] = {}
        schemas: dict[int, str] = {}
        complete = False
        with open(f, 'rb') as stream:
            reader = StreamReader(stream, validate_crcs=True)
            try:
                for rec in reader.records:
                    if isinstance(rec, Schema):
                        schemas[rec.id] = rec.name
                    elif isinstance(rec, Channel):
                        channels[rec.id] = (rec.topic, schemas.get(rec.schema_id, ''))
                        report.types.setdefault(rec.topic, schemas.get(rec.schema_id, ''))
                        report.counts.setdefault(rec.topic, 0)
                    elif isinstance(rec, Message):
                        topic, msgtype = channels[rec.channel_id]
                        report.counts[topic] += 1
                        if topic_filter is None or topic_filter(topic):
                            yield topic, msgtype, rec.log_time, rec.data
                complete = True
            except InvalidMagic as err:
                if stream.tell() <= 8:
                    raise ValueError(f'{f}: not an MCAP file') from err
            except Exception:   # a partly written chunk or record: end of what was saved
                pass
        if not complete:
            report.truncated.append(f.name)


def deserialize(cdr: bytes, msgtype: str):
    """A message object (rosbags types) from CDR bytes."""
    return _typestore().deserialize_cdr(cdr, msgtype)
