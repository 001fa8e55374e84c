"""
The one bag writer and reader of the suite: rosbag2 layout, MCAP storage (DESIGN.md, Bags).

A bag is a folder with ``metadata.yaml`` (rosbag2_bagfile_information, version 9) and
``<name>_0.mcap``: profile ``ros2``, schemas in ``ros2msg`` encoding (the .msg text, then each
dependency after a line of 80 ``=`` and ``MSG: pkg/msg/Type``, as rosbag2 joins them), message
encoding ``cdr``, channel metadata ``offered_qos_profiles`` (YAML text) and
``topic_type_hash`` (RIHS01). The scenario (file text, parameters, software version) is stored
as an MCAP metadata record ``vf_path_following/scenario`` and, in short, in ``custom_data``.

Crash safety: chunks are small and flushed as they close; ``metadata.yaml`` is written at the
start with ``closed_cleanly: 'false'`` and rewritten at the end. The reader takes a bag whose
writer was killed: it yields every message up to the last complete chunk and says the bag was
not closed cleanly.
"""

import io
import json
import os
import re
import struct
import sys
from dataclasses import dataclass, field
from typing import Any, BinaryIO, Iterator

import yaml
from mcap.data_stream import ReadDataStream
from mcap.opcode import Opcode
from mcap.records import Channel, Chunk, DataEnd, Footer, Header, Message, Metadata, Schema
from mcap.stream_reader import breakup_chunk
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


def _field_types(text: str, package: str) -> list[str]:
    deps = []
    for line in text.splitlines():
        line = line.split('#', 1)[0].strip()
        if not line:
            continue
        ftype = line.split()[0]
        words = line.split()
        if len(words) > 1 and '=' in words[1]:
            continue  # a constant
        base = re.sub(r'\[.*\]$', '', ftype)
        base = base.split('<=')[0]
        if base in PRIMITIVES:
            continue
        if '/' not in base:
            base = package + '/' + base
        pkg, name = base.split('/')[0], base.split('/')[-1]
        deps.append('%s/msg/%s' % (pkg, name))
    return deps


def message_definition(type_name: str) -> str:
    """Return the complete ros2msg definition of ``pkg/msg/Type`` with its dependencies."""
    with open(_interface_file(type_name, '.msg'), encoding='utf-8') as f:
        top = f.read()
    parts = [top.rstrip('\n')]
    seen = {type_name}
    queue = _field_types(top, type_name.split('/')[0])
    while queue:
        dep = queue.pop(0)
        if dep in seen:
            continue
        seen.add(dep)
        with open(_interface_file(dep, '.msg'), encoding='utf-8') as f:
            text = f.read()
        parts.append('%s\nMSG: %s\n%s' % (DELIMITER, dep, text.rstrip('\n')))
        queue.extend(_field_types(text, dep.split('/')[0]))
    return '\n'.join(parts) + '\n'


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
        self._write_metadata(clean=False)

    def add_topic(self, name: str, type_name: str, qos: list) -> None:
        """Register a topic (once) with its offered QoS profiles (:func:`qos_dict` list)."""
        if name in self.topics:
            return
        if type_name not in self._schemas:
            self._schemas[type_name] = self._w.register_schema(
                type_name, 'ros2msg', message_definition(type_name).encode())
        meta = {'offered_qos_profiles': yaml.safe_dump(qos, sort_keys=False),
                'topic_type_hash': type_hash(type_name)}
        cid = self._w.register_channel(name, 'cdr', self._schemas[type_name], meta)
        self.topics[name] = _Topic(name, type_name, qos, cid)

    def write(self, topic: str, log_time_ns: int, data: bytes) -> None:
        """Write one serialized message at ``log_time_ns`` (sim time) [ns]."""
        t = self.topics[topic]
        t.count += 1
        self._w.add_message(t.channel_id, log_time_ns, data, log_time_ns, t.count)
        if self.first_ns is None:
            self.first_ns = log_time_ns
        self.first_ns = min(self.first_ns, log_time_ns)
        self.last_ns = max(self.last_ns, log_time_ns)

    def flush(self) -> None:
        """Push completed chunks to the disk."""
        self._f.flush()

    def close(self) -> None:
        """Finish the MCAP file (summary, footer) and write the final metadata.yaml."""
        if self.closed:
            return
        self._w.finish()
        self._f.close()
        self.closed = True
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


# --- reading --------------------------------------------------------------------------------
@dataclass
class BagContents:
    """Everything read from one bag."""

    path: str                                   #: the .mcap file
    metadata: dict                              #: metadata.yaml's bagfile information ({} if none)
    topics: dict[str, str]                      #: topic -> type
    channel_meta: dict[str, dict[str, str]]     #: topic -> channel metadata
    schemas: dict[str, tuple[str, str]]         #: type -> (encoding, text)
    messages: list[tuple[str, int, bytes]]      #: (topic, log_time_ns, cdr bytes), file order
    scenario: dict[str, str] = field(default_factory=dict)
    profile: str = ''
    complete: bool = True                       #: the file ended with its footer
    problem: str = ''                           #: why it is incomplete

    def count(self, topic: str) -> int:
        """Return the number of messages on ``topic``."""
        return sum(1 for m in self.messages if m[0] == topic)


def find_mcap(path: str) -> tuple[str, dict]:
    """Resolve a bag folder or .mcap path to (mcap file, metadata info or {})."""
    if not os.path.exists(path):
        raise BagError('no such bag: %s' % path)
    info: dict = {}
    if os.path.isdir(path):
        meta_path = os.path.join(path, 'metadata.yaml')
        files = []
        if os.path.isfile(meta_path):
            try:
                with open(meta_path, encoding='utf-8') as f:
                    info = (yaml.safe_load(f) or {}).get('rosbag2_bagfile_information', {})
            except yaml.YAMLError as exc:
                raise BagError('%s: metadata.yaml is not valid YAML (%s)'
                               % (path, str(exc).splitlines()[0])) from None
            if info.get('storage_identifier') not in (None, 'mcap'):
                raise BagError('%s: storage %r is not mcap' % (path,
                                                               info.get('storage_identifier')))
            files = [os.path.join(path, p) for p in info.get('relative_file_paths', [])]
        if not files:
            files = sorted(os.path.join(path, f) for f in os.listdir(path)
                           if f.endswith('.mcap'))
        if not files:
            raise BagError('%s: no .mcap file in the bag folder' % path)
        mcap_path = files[0]
        if not os.path.isfile(mcap_path):
            raise BagError('%s: listed file %s is missing' % (path, os.path.basename(mcap_path)))
    else:
        mcap_path = path
    with open(mcap_path, 'rb') as f:
        if f.read(len(MCAP_MAGIC)) != MCAP_MAGIC:
            raise BagError('%s: not an MCAP file' % mcap_path)
    return mcap_path, info


_MSG = struct.Struct('<HIQQ')   # Message record: channel_id, sequence, log_time, publish_time


def _chunk_records(chunk: Chunk) -> Iterator[tuple[int, Any]]:
    """Yield (opcode, record-or-tuple) of a chunk; messages as (channel_id, log_time, data)."""
    if chunk.compression == 'zstd':
        import zstandard
        data = zstandard.ZstdDecompressor().decompress(chunk.data, chunk.uncompressed_size)
    elif chunk.compression == 'lz4':
        import lz4.frame
        data = lz4.frame.decompress(chunk.data)
    elif chunk.compression == '':
        data = chunk.data
    else:
        raise BagError('unknown chunk compression %r' % chunk.compression)
    pos, end = 0, len(data)
    while pos < end:
        opcode = data[pos]
        length = int.from_bytes(data[pos + 1:pos + 9], 'little')
        body = pos + 9
        if opcode == Opcode.MESSAGE:
            cid, _seq, log_time, _pub = _MSG.unpack_from(data, body)
            yield opcode, (cid, log_time, data[body + _MSG.size:body + length])
        elif opcode in (Opcode.CHANNEL, Opcode.SCHEMA):
            for rec in breakup_chunk(Chunk(compression='', data=data[pos:body + length],
                                           message_end_time=0, message_start_time=0,
                                           uncompressed_crc=0,
                                           uncompressed_size=body + length - pos)):
                yield opcode, rec
        pos = body + length


_TOP = {Opcode.HEADER: Header, Opcode.SCHEMA: Schema, Opcode.CHANNEL: Channel,
        Opcode.METADATA: Metadata, Opcode.CHUNK: Chunk, Opcode.MESSAGE: Message,
        Opcode.DATA_END: DataEnd, Opcode.FOOTER: Footer}


def _records(f: BinaryIO) -> Iterator[Any]:
    """
    Yield the top-level records of an MCAP file that a reader of messages needs.

    Indexes and statistics (message indexes after every chunk, the summary) are skipped by
    seeking; a record cut short by the end of the file raises EOFError.
    """
    if f.read(len(MCAP_MAGIC)) != MCAP_MAGIC:
        raise BagError('not an MCAP file')
    while True:
        head = f.read(9)
        if not head:
            raise EOFError('end of file before the footer')
        if len(head) < 9:
            raise EOFError('record header cut short')
        opcode, length = head[0], int.from_bytes(head[1:9], 'little')
        cls = _TOP.get(opcode)
        if cls is None:
            here = f.tell()
            f.seek(0, os.SEEK_END)
            if f.tell() < here + length:
                raise EOFError('record cut short')
            f.seek(here + length)
            continue
        body = f.read(length)
        if len(body) < length:
            raise EOFError('%s record cut short' % cls.__name__)
        stream = ReadDataStream(io.BytesIO(body))
        rec = Message.read(stream, length) if cls is Message else cls.read(stream)
        yield rec
        if cls is Footer:
            return


def read_bag(path: str, topics: set[str] | None = None) -> BagContents:
    """Read a bag (folder or .mcap) up to its end or its last complete chunk."""
    mcap_path, info = find_mcap(path)
    channels: dict[int, Channel] = {}
    schemas: dict[int, Schema] = {}
    out = BagContents(mcap_path, info, {}, {}, {}, [])
    ended = False

    def on_channel(rec: Channel) -> None:
        channels[rec.id] = rec
        sch = schemas.get(rec.schema_id)
        out.topics[rec.topic] = sch.name if sch else ''
        out.channel_meta[rec.topic] = dict(rec.metadata)
        if topics is None or rec.topic in topics:
            wanted[rec.id] = rec.topic

    def on_schema(rec: Schema) -> None:
        schemas[rec.id] = rec
        out.schemas[rec.name] = (rec.encoding, rec.data.decode('utf-8', 'replace'))

    wanted: dict[int, str] = {}
    with open(mcap_path, 'rb') as f:
        try:
            for rec in _records(f):
                if isinstance(rec, Chunk):
                    for opcode, item in _chunk_records(rec):
                        if opcode == Opcode.MESSAGE:
                            topic = wanted.get(item[0])
                            if topic is not None:
                                out.messages.append((topic, item[1], item[2]))
                        elif isinstance(item, Channel):
                            on_channel(item)
                        elif isinstance(item, Schema):
                            on_schema(item)
                elif isinstance(rec, Message):
                    topic = wanted.get(rec.channel_id)
                    if topic is not None:
                        out.messages.append((topic, rec.log_time, rec.data))
                elif isinstance(rec, Channel):
                    on_channel(rec)
                elif isinstance(rec, Schema):
                    on_schema(rec)
                elif isinstance(rec, Header):
                    out.profile = rec.profile
                    if rec.profile != 'ros2':
                        raise BagError('%s: MCAP profile is %r, not ros2' % (mcap_path,
                                                                             rec.profile))
                elif isinstance(rec, Metadata) and rec.name == SCENARIO_RECORD:
                    out.scenario = dict(rec.metadata)
                elif isinstance(rec, Footer):
                    ended = True       # the whole file, summary included, is there
        except BagError:
            raise
        except Exception as exc:  # noqa: B902 - any failure mid-file is a truncation
            out.problem = '%s: %s' % (type(exc).__name__, exc)
    if not ended:
        out.complete = False
        out.problem = out.problem or 'the file ends without its footer'
    return out


# --- fast CDR decoding of the suite's per-step messages ---------------------------------------
_F64 = struct.Struct('<d')
_STAMP = struct.Struct('<iI')
_POSE = struct.Struct('<7d')   # position x, y, z; orientation x, y, z, w
_VEC3 = struct.Struct('<3d')


def decode_float64(data: bytes) -> float:
    """std_msgs/Float64 from little-endian CDR (4-byte encapsulation, then the double)."""
    if data[1] != 1:
        raise BagError('Float64: not little-endian CDR')
    return _F64.unpack_from(data, 4)[0]


def decode_stamp_ns(data: bytes) -> int:
    """Return the leading builtin_interfaces/Time [ns] of a CDR message (a header or Clock)."""
    sec, nsec = _STAMP.unpack_from(data, 4)    # after the 4-byte encapsulation header
    return sec * 1_000_000_000 + nsec


def _align(pos: int, n: int) -> int:
    return pos + (-pos % n)


def decode_odometry(data: bytes) -> tuple:
    """
    nav_msgs/Odometry from little-endian CDR, without building message objects.

    Returns (sec, nanosec, px, py, qx, qy, qz, qw, vx, vy, wz): header stamp, pose position
    x, y, orientation, twist linear x, y and angular z. Offsets follow CDR alignment, counted
    from after the 4-byte encapsulation header.
    """
    if data[1] != 1:
        raise BagError('Odometry: not little-endian CDR')
    buf = memoryview(data)[4:]
    sec, nsec = _STAMP.unpack_from(buf, 0)
    pos = 8
    for _ in range(2):                       # frame_id, child_frame_id
        pos = _align(pos, 4)
        n = int.from_bytes(buf[pos:pos + 4], 'little')
        pos += 4 + n
    pos = _align(pos, 8)
    px, py, _pz, qx, qy, qz, qw = _POSE.unpack_from(buf, pos)
    pos += 7 * 8 + 36 * 8                    # pose, pose covariance
    vx, vy, _vz = _VEC3.unpack_from(buf, pos)
    _ax, _ay, wz = _VEC3.unpack_from(buf, pos + 24)
    return sec, nsec, px, py, qx, qy, qz, qw, vx, vy, wz


def message_class(type_name: str) -> Any:
    """Import the Python class of ``pkg/msg/Type``."""
    import importlib
    pkg, _, name = type_name.split('/')
    return getattr(importlib.import_module('%s.msg' % pkg), name)


def iter_decoded(bag: BagContents, topic: str) -> Iterator[tuple[int, Any]]:
    """Yield (log_time_ns, message) of one topic, deserialized with rclpy."""
    from rclpy.serialization import deserialize_message
    cls = message_class(bag.topics[topic])
    for t, ts, data in bag.messages:
        if t == topic:
            yield ts, deserialize_message(data, cls)


def closed_cleanly(bag: BagContents) -> bool:
    """Return True when the MCAP ended with its footer and metadata.yaml says so."""
    custom = bag.metadata.get('custom_data') or {}
    return bag.complete and custom.get('closed_cleanly', 'true') == 'true'
