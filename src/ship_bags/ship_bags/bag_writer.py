"""
The one bag writer of the suite: rosbag2 layout, MCAP storage (docs/bags.md).

A bag is a folder with ``metadata.yaml`` (rosbag2_bagfile_information, version 9) and
``<name>_0.mcap``: profile ``ros2``, schemas in ``ros2msg`` encoding (the .msg text, then each
dependency after a line of 80 ``=`` and ``MSG: pkg/Type``, as rosbag2 joins them:
:mod:`ship_bags.msg_schema`), message encoding ``cdr``, channel metadata
``offered_qos_profiles`` (YAML text, :func:`qos_dict`) and ``topic_type_hash`` (RIHS01). The
scenario (file text, parameters, software version) is stored as an MCAP metadata record
``vf_path_following/scenario`` (:data:`ship_bags.bag_format.SCENARIO_RECORD`) and, in
short, in ``custom_data``.

Crash safety: chunks are small and flushed as they close; ``metadata.yaml`` is written at the
start with ``closed_cleanly: 'false'`` and rewritten at the end. The first one is padded with
comment lines to :data:`METADATA_RESERVE` bytes, so that a full disk still takes the final
one, written over it in place when a new file cannot be written (no stray ``.tmp`` is left).
A write error (a full disk) makes the writer refuse every later write with the reason
(BagError) and leave the file as the disk took it: a prefix of the MCAP stream, never a gap
in it. Reading is :mod:`ship_bags.bag_reader`'s (through ``rosbags``); it takes a bag whose
writer was killed up to its last complete chunk and says the bag was not closed cleanly.

Signals never land inside a write: each write to the file (a message, a topic, a flush, the
close) is a :func:`ship_common.interrupts.deferred` section, so a SIGINT's exception comes
between two messages, never inside a chunk. A message counts once its write has returned.

The file proves the metadata: :meth:`BagWriter.finish` ends the MCAP file and reads it back
as the readers do (summary, chunk indexes, every chunk decompressed with its CRC checked,
:func:`read_back`); the final metadata.yaml holds the counts read from the file, and says
``closed_cleanly: 'true'`` only when the file reads back and holds every message written
(otherwise ``'false'`` with ``readback_error``). :func:`amend_custom_data` adds what a
supervisor learns afterwards (run_mission: the states the sim produced that the bag lacks).
"""

import os
from dataclasses import dataclass
from typing import Any, BinaryIO

import yaml
from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer

from ship_bags.bag_format import BagError, SCENARIO_RECORD
from ship_bags.msg_schema import message_definition, type_hash
from ship_common.interrupts import deferred

INFINITE = {'sec': 9223372036, 'nsec': 854775807}
#: Bytes the first metadata.yaml takes on the disk, for the last one to fit a full disk.
METADATA_RESERVE = 65536


def qos_dict(reliability: str, durability: str, depth: int = 0,
             history: str = 'unknown') -> dict:
    """One offered QoS profile in rosbag2's metadata form (Jazzy)."""
    return {'history': history, 'depth': depth, 'reliability': reliability,
            'durability': durability, 'deadline': dict(INFINITE), 'lifespan': dict(INFINITE),
            'liveliness': 'automatic', 'liveliness_lease_duration': dict(INFINITE),
            'avoid_ros_namespace_conventions': False}


@dataclass
class FileCounts:
    """What an MCAP file holds, read back from it: per topic, the count and the last log time."""

    counts: dict[str, int]
    last_ns: dict[str, int]


def read_back(path: str) -> FileCounts:
    """
    Read a finished MCAP file as rosbags and Foxglove do; return its messages per topic.

    Through the summary and chunk indexes, every chunk decompressed and its CRC checked.
    A file that does not read so raises BagError with the reason.
    """
    counts: dict[str, int] = {}
    last: dict[str, int] = {}
    try:
        with open(path, 'rb') as f:
            for _schema, channel, message in make_reader(f, validate_crcs=True).iter_messages():
                counts[channel.topic] = counts.get(channel.topic, 0) + 1
                last[channel.topic] = max(message.log_time, last.get(channel.topic, 0))
    except (McapError, OSError, ValueError, KeyError, EOFError) as exc:
        raise BagError('%s does not read back: %s' % (path, exc or type(exc).__name__)) from None
    except Exception as exc:  # noqa: B902 - zstd and struct errors of a damaged file
        raise BagError('%s does not read back: %s: %s'
                       % (path, type(exc).__name__, exc)) from None
    return FileCounts(counts, last)


def amend_custom_data(folder: str, updates: dict[str, str]) -> None:
    """Set ``updates`` in the custom_data of the bag's metadata.yaml (through a .tmp file)."""
    path = os.path.join(folder, 'metadata.yaml')
    with open(path, encoding='utf-8') as f:
        doc = yaml.safe_load(f)
    info = doc['rosbag2_bagfile_information']
    info['custom_data'] = dict(info.get('custom_data') or {}, **updates)
    with deferred():
        with open(path + '.tmp', 'w', encoding='utf-8') as f:
            yaml.safe_dump(doc, f, sort_keys=False)
        os.replace(path + '.tmp', path)


@dataclass
class _Topic:
    name: str
    type_name: str
    qos: list
    channel_id: int
    count: int = 0


class BagWriter:
    """Write a rosbag2-layout MCAP bag; ``close()`` finishes it, a crash leaves it readable."""

    def __init__(self, folder: str, custom_data: dict[str, str] | None = None,
                 scenario_record: dict[str, str] | None = None, chunk_size: int = 32768,
                 library: str = 'vf-path-following') -> None:
        if os.path.exists(folder):
            raise BagError('bag folder %s exists already' % folder)
        os.makedirs(folder)
        self.folder = folder
        self.name = os.path.basename(os.path.normpath(folder))
        self.file_name = self.name + '_0.mcap'
        self._f: BinaryIO = open(os.path.join(folder, self.file_name), 'wb')
        self._w = Writer(self._f, chunk_size=chunk_size, compression=CompressionType.ZSTD)
        self._w.start(profile='ros2', library=library)
        self.custom_data = dict(custom_data or {})
        if scenario_record:
            self._w.add_metadata(SCENARIO_RECORD, scenario_record)
        self._schemas: dict[str, int] = {}
        self.topics: dict[str, _Topic] = {}
        self.first_ns: int | None = None
        self.last_ns = 0
        self.closed = False
        self.finished = False
        self.error: OSError | None = None      #: the first write error
        self.file: FileCounts | None = None     #: what the finished file holds (finish)
        self.readback_error = ''                #: why the finished file did not read back
        self._write_metadata(clean=False, reserve=METADATA_RESERVE)

    def _guard(self, action: Any, *args: Any) -> Any:
        """Run a write to the file; on an OSError remember it and raise BagError from then on."""
        if self.error is not None:
            raise BagError('%s: writing stopped after an error: %s' % (self.folder, self.error))
        try:
            return action(*args)
        except OSError as exc:
            self.error = exc
            raise BagError('%s: %s' % (self.folder, exc)) from None

    def add_topic(self, name: str, type_name: str, qos: list) -> None:
        """Register a topic (once) with its offered QoS profiles (:func:`qos_dict` list)."""
        if name in self.topics:
            return
        meta = {'offered_qos_profiles': yaml.safe_dump(qos, sort_keys=False),
                'topic_type_hash': type_hash(type_name)}
        definition = message_definition(type_name).encode()
        with deferred():
            if type_name not in self._schemas:
                self._schemas[type_name] = self._guard(
                    self._w.register_schema, type_name, 'ros2msg', definition)
            cid = self._guard(self._w.register_channel, name, 'cdr', self._schemas[type_name],
                              meta)
            self.topics[name] = _Topic(name, type_name, qos, cid)

    def write(self, topic: str, log_time_ns: int, data: bytes) -> None:
        """Write one serialized message at ``log_time_ns`` (sim time) [ns]."""
        t = self.topics[topic]
        with deferred():       # a signal's exception after the message, not inside a chunk
            self._guard(self._w.add_message, t.channel_id, log_time_ns, data, log_time_ns,
                        t.count + 1)
            t.count += 1       # counted once written
            if self.first_ns is None:
                self.first_ns = log_time_ns
            self.first_ns = min(self.first_ns, log_time_ns)
            self.last_ns = max(self.last_ns, log_time_ns)

    def flush(self) -> None:
        """Push completed chunks to the disk."""
        with deferred():
            self._guard(self._f.flush)

    def written(self) -> dict[str, int]:
        """Return the messages written per topic (each counted once its write returned)."""
        return {t.name: t.count for t in self.topics.values() if t.count}

    def finish(self) -> FileCounts | None:
        """
        End the MCAP file (summary, footer) and read it back (:func:`read_back`), once.

        Returns what the file holds, or None when it does not read back (``readback_error``)
        or a write error stopped the writing (``error``). Nothing can be written after it.
        """
        if self.finished:
            return self.file
        self.finished = True
        with deferred():
            if self.error is None:
                try:
                    self._w.finish()
                    self._f.close()
                except OSError as exc:
                    self.error = exc
            if self.error is not None:
                return None
            try:
                self.file = read_back(os.path.join(self.folder, self.file_name))
            except BagError as exc:
                self.readback_error = str(exc)
                return None
            if self.file.counts != self.written():
                self.readback_error = 'the file holds %s, %s were written' % (
                    _counts_text(self.file.counts), _counts_text(self.written()))
        return self.file

    def proven(self) -> bool:
        """Return True when the finished file read back with every message written."""
        return (self.finished and self.error is None and self.file is not None
                and not self.readback_error)

    def close(self) -> None:
        """
        Finish the MCAP file (summary, footer) and write the final metadata.yaml.

        After a write error nothing more is written to the MCAP file; metadata.yaml keeps
        ``closed_cleanly: 'false'`` and, where the disk takes it, ``write_error``.
        """
        if self.closed:
            return
        with deferred():
            self._close()

    def _close(self) -> None:
        self.finish()
        self.closed = True
        if self.error is None:
            if self.readback_error:
                self.custom_data['readback_error'] = self.readback_error
            try:
                self._write_metadata(clean=self.proven())
                return
            except OSError as exc:
                self.error = exc
        try:
            self._f.close()
        except OSError:
            pass      # what the buffer still held did not fit either
        self.custom_data['write_error'] = str(self.error)
        try:
            self._write_metadata(clean=False)
        except OSError:
            pass      # the first metadata.yaml (closed_cleanly: 'false') stays

    def _write_metadata(self, clean: bool, reserve: int = 0) -> None:
        """
        Write metadata.yaml through a .tmp file; on a full disk, over the old one in place.

        ``reserve``: pad the file with comment lines to this many bytes (the first one).
        """
        text = self._metadata_text(clean)
        if len(text) < reserve:
            pad = reserve - len(text)
            line = '#' * 79 + '\n'
            text += line * (pad // len(line)) + '#' * (pad % len(line))
        path = os.path.join(self.folder, 'metadata.yaml')
        tmp = path + '.tmp'
        try:
            with open(tmp, 'w', encoding='utf-8') as f:
                f.write(text)
            os.replace(tmp, path)
            return
        except OSError:
            try:
                os.remove(tmp)
            except OSError:
                pass
            if not os.path.exists(path):
                raise
        # The disk is full: write over the reserved bytes of the old file, padded to its size.
        data = text.encode('utf-8')
        size = os.path.getsize(path)
        if len(data) > size:
            raise OSError('metadata.yaml (%d bytes) does not fit the %d bytes reserved'
                          % (len(data), size))
        rest = size - len(data)
        if rest:
            data += b'\n' + b'#' * (rest - 1)     # a comment to the end of the old file
        with open(path, 'r+b') as f:
            f.write(data)
            f.flush()

    def _count(self, t: _Topic) -> int:
        """Return a topic's count: read back from the finished file, else as written."""
        return self.file.counts.get(t.name, 0) if self.file is not None else t.count

    def _metadata_text(self, clean: bool) -> str:
        start = self.first_ns or 0
        duration = max(self.last_ns - start, 0) if self.first_ns is not None else 0
        count = sum(self._count(t) for t in self.topics.values())
        custom = dict(self.custom_data, closed_cleanly='true' if clean else 'false')
        info = {
            'version': 9,
            'storage_identifier': 'mcap',
            'duration': {'nanoseconds': duration},
            'starting_time': {'nanoseconds_since_epoch': start},
            'message_count': count,
            'topics_with_message_count': [
                {'topic_metadata': {'name': t.name, 'type': t.type_name,
                                    'serialization_format': 'cdr',
                                    'offered_qos_profiles': t.qos,
                                    'type_description_hash': type_hash(t.type_name)},
                 'message_count': self._count(t)} for t in self.topics.values()],
            'compression_format': '',
            'compression_mode': '',
            'relative_file_paths': [self.file_name],
            'files': [{'path': self.file_name,
                       'starting_time': {'nanoseconds_since_epoch': start},
                       'duration': {'nanoseconds': duration}, 'message_count': count}],
            'custom_data': custom,
            'ros_distro': 'jazzy',
        }
        return yaml.safe_dump({'rosbag2_bagfile_information': info}, sort_keys=False)


def _counts_text(counts: dict[str, int]) -> str:
    return '{%s}' % ', '.join('%s: %d' % kv for kv in sorted(counts.items()))
