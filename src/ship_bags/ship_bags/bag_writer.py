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
start with ``closed_cleanly: 'false'`` and rewritten at the end. A write error (a full disk)
makes the writer refuse every later write with the reason (BagError) and leave the file as
the disk took it: a prefix of the MCAP stream, never a gap in it. Reading is
:mod:`ship_bags.bag_reader`'s (through ``rosbags``); it takes a bag whose writer was
killed up to its last complete chunk and says the bag was not closed cleanly.
"""

import os
from dataclasses import dataclass
from typing import Any, BinaryIO

import yaml
from mcap.writer import CompressionType, Writer

from ship_bags.bag_format import BagError, SCENARIO_RECORD
from ship_bags.msg_schema import message_definition, type_hash

INFINITE = {'sec': 9223372036, 'nsec': 854775807}


def qos_dict(reliability: str, durability: str, depth: int = 0,
             history: str = 'unknown') -> dict:
    """One offered QoS profile in rosbag2's metadata form (Jazzy)."""
    return {'history': history, 'depth': depth, 'reliability': reliability,
            'durability': durability, 'deadline': dict(INFINITE), 'lifespan': dict(INFINITE),
            'liveliness': 'automatic', 'liveliness_lease_duration': dict(INFINITE),
            'avoid_ros_namespace_conventions': False}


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
        self.error: OSError | None = None      #: the first write error
        self._write_metadata(clean=False)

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
        if type_name not in self._schemas:
            self._schemas[type_name] = self._guard(
                self._w.register_schema, type_name, 'ros2msg',
                message_definition(type_name).encode())
        meta = {'offered_qos_profiles': yaml.safe_dump(qos, sort_keys=False),
                'topic_type_hash': type_hash(type_name)}
        cid = self._guard(self._w.register_channel, name, 'cdr', self._schemas[type_name], meta)
        self.topics[name] = _Topic(name, type_name, qos, cid)

    def write(self, topic: str, log_time_ns: int, data: bytes) -> None:
        """Write one serialized message at ``log_time_ns`` (sim time) [ns]."""
        t = self.topics[topic]
        self._guard(self._w.add_message, t.channel_id, log_time_ns, data, log_time_ns,
                    t.count + 1)
        t.count += 1
        if self.first_ns is None:
            self.first_ns = log_time_ns
        self.first_ns = min(self.first_ns, log_time_ns)
        self.last_ns = max(self.last_ns, log_time_ns)

    def flush(self) -> None:
        """Push completed chunks to the disk."""
        self._guard(self._f.flush)

    def close(self) -> None:
        """
        Finish the MCAP file (summary, footer) and write the final metadata.yaml.

        After a write error nothing more is written to the MCAP file; metadata.yaml keeps
        ``closed_cleanly: 'false'`` and, where the disk takes it, ``write_error``.
        """
        if self.closed:
            return
        self.closed = True
        if self.error is None:
            try:
                self._w.finish()
                self._f.close()
            except OSError as exc:
                self.error = exc
        if self.error is not None:
            try:
                self._f.close()
            except OSError:
                pass      # what the buffer still held did not fit either
            self.custom_data['write_error'] = str(self.error)
            try:
                self._write_metadata(clean=False)
            except OSError:
                pass      # the first metadata.yaml (closed_cleanly: 'false') stays
            return
        self._write_metadata(clean=True)

    def _write_metadata(self, clean: bool) -> None:
        start = self.first_ns or 0
        duration = max(self.last_ns - start, 0) if self.first_ns is not None else 0
        count = sum(t.count for t in self.topics.values())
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
                 'message_count': t.count} for t in self.topics.values()],
            'compression_format': '',
            'compression_mode': '',
            'relative_file_paths': [self.file_name],
            'files': [{'path': self.file_name,
                       'starting_time': {'nanoseconds_since_epoch': start},
                       'duration': {'nanoseconds': duration}, 'message_count': count}],
            'custom_data': custom,
            'ros_distro': 'jazzy',
        }
        tmp = os.path.join(self.folder, 'metadata.yaml.tmp')
        with open(tmp, 'w', encoding='utf-8') as f:
            yaml.safe_dump({'rosbag2_bagfile_information': info}, f, sort_keys=False)
        os.replace(tmp, os.path.join(self.folder, 'metadata.yaml'))
