"""
The one bag writer of the suite: rosbag2 layout, MCAP storage (DESIGN.md, Bags).

A bag is a folder with ``metadata.yaml`` (rosbag2_bagfile_information, version 9) and
``<name>_0.mcap``: profile ``ros2``, schemas in ``ros2msg`` encoding (the .msg text, then each
dependency after a line of 80 ``=`` and ``MSG: pkg/Type``, as rosbag2 joins them), message
encoding ``cdr``, channel metadata ``offered_qos_profiles`` (YAML text) and
``topic_type_hash`` (RIHS01). The scenario (file text, parameters, software version) is stored
as an MCAP metadata record ``vf_path_following/scenario`` and, in short, in ``custom_data``.

Crash safety: chunks are small and flushed as they close; ``metadata.yaml`` is written at the
start with ``closed_cleanly: 'false'`` and rewritten at the end. A write error (a full disk)
makes the writer refuse every later write with the reason (BagError) and leave the file as
the disk took it: a prefix of the MCAP stream, never a gap in it. Reading is
:mod:`mission_tools.bag_reader`'s (through ``rosbags``); it takes a bag whose writer was
killed up to its last complete chunk and says the bag was not closed cleanly.
"""

import json
import os
import re
import struct
import sys
from dataclasses import dataclass
from typing import Any, BinaryIO

import yaml
from mcap.writer import CompressionType, Writer

SCENARIO_RECORD = 'vf_path_following/scenario'
PRIMITIVES = {'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16', 'uint16',
              'int32', 'uint32', 'int64', 'uint64', 'string', 'wstring'}
DELIMITER = '=' * 80
INFINITE = {'sec': 9223372036, 'nsec': 854775807}
MCAP_MAGIC = b'\x89MCAP0\r\n'


class BagError(Exception):
    """A bag that cannot be read: the message is one line for the user."""


# --- type information -----------------------------------------------------------------------
def _share_dirs() -> list[str]:
    dirs = [os.path.join(p, 'share') for p in os.environ.get('AMENT_PREFIX_PATH', '').split(
        os.pathsep) if p]
    dirs.append(os.path.join(sys.prefix, 'share'))
    return dirs


def _interface_file(type_name: str, ext: str) -> str:
    pkg, kind, name = type_name.split('/')
    for d in _share_dirs():
        path = os.path.join(d, pkg, kind, name + ext)
        if os.path.isfile(path):
            return path
    raise BagError('no %s definition found for %s' % (ext, type_name))


def _field_types(text: str, package: str) -> set[str]:
    """
    Return the non-primitive field types of a .msg text, as the fields spell them.

    A type without a package gets the package of the message it appears in (``Header`` in a
    std_msgs message is ``std_msgs/Header``); constants and comments are skipped.
    """
    deps = set()
    for line in text.splitlines():
        words = line.split('#', 1)[0].split()
        if not words or (len(words) > 1 and '=' in words[1]):
            continue  # blank, comment or a constant
        base = re.sub(r'\[.*\]$', '', words[0]).split('<=')[0]
        if base in PRIMITIVES:
            continue
        deps.add(base if '/' in base else package + '/' + base)
    return deps


def message_definition(type_name: str) -> str:
    """
    Return the complete ros2msg definition of ``pkg/msg/Type``, as rosbag2 writes it.

    Like rosbag2_cpp's LocalMessageDefinitionSource: the root .msg text as shipped, then,
    depth first and each only once, every dependency in sorted order of the names the fields
    spell (``std_msgs/Header``, not ``std_msgs/msg/Header``): a newline, a line of 80 ``=``,
    ``MSG: pkg/Type`` and that type's .msg text.
    """
    seen: set[str] = set()

    def text_of(pkg: str, name: str) -> str:
        with open(_interface_file('%s/msg/%s' % (pkg, name), '.msg'), encoding='utf-8') as f:
            text = f.read()
        out = [text]
        for dep in sorted(_field_types(text, pkg)):
            if dep not in seen:
                seen.add(dep)
                dep_pkg, dep_name = dep.split('/')
                out.append('\n%s\nMSG: %s\n%s' % (DELIMITER, dep, text_of(dep_pkg, dep_name)))
        return ''.join(out)

    pkg, _, name = type_name.split('/')
    return text_of(pkg, name)


def type_hash(type_name: str) -> str:
    """Return the RIHS01 type hash of ``pkg/msg/Type`` (from its type description JSON)."""
    with open(_interface_file(type_name, '.json'), encoding='utf-8') as f:
        doc = json.load(f)
    for h in doc.get('type_hashes', []):
        if h.get('type_name') == type_name:
            return h['hash_string']
    raise BagError('no type hash for %s' % type_name)


def qos_dict(reliability: str, durability: str, depth: int = 0,
             history: str = 'unknown') -> dict:
    """One offered QoS profile in rosbag2's metadata form (Jazzy)."""
    return {'history': history, 'depth': depth, 'reliability': reliability,
            'durability': durability, 'deadline': dict(INFINITE), 'lifespan': dict(INFINITE),
            'liveliness': 'automatic', 'liveliness_lease_duration': dict(INFINITE),
            'avoid_ros_namespace_conventions': False}


# --- writing --------------------------------------------------------------------------------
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


# --- helpers of the recorder and the player ---------------------------------------------------
_STAMP = struct.Struct('<iI')


def decode_stamp_ns(data: bytes) -> int:
    """Return the leading builtin_interfaces/Time [ns] of a CDR message (a header or Clock)."""
    sec, nsec = _STAMP.unpack_from(data, 4)    # after the 4-byte encapsulation header
    return sec * 1_000_000_000 + nsec


def message_class(type_name: str) -> Any:
    """Import the Python class of ``pkg/msg/Type``."""
    import importlib
    pkg, _, name = type_name.split('/')
    return getattr(importlib.import_module('%s.msg' % pkg), name)
