"""
Read any rosbag2 bag through the ``rosbags`` library (docs/bags.md).

Bags of any rosbag2 writer open: folders with ``metadata.yaml`` and MCAP or sqlite3 storage,
or a bare ``.mcap`` / ``.db3`` file. Messages are deserialized with a ``rosbags`` typestore
built from the definitions stored in the bag (ROS 2 Jazzy's types where a bag stores none);
rosbags also checks every stored RIHS01 type hash against those definitions.

Crash safety: ``rosbags`` reads MCAP files through their footer and summary, which a writer
that was killed never wrote. Such a file is read by the fallback, the ``mcap`` library's
stream reader: every message up to the last complete chunk, with ``complete`` False, the
reason in ``problem`` and ``reader`` naming the fallback.
"""

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterator, Union

import yaml
from mcap.reader import make_reader
from mcap.records import Channel, Header, Message, Metadata, Schema
from mcap.stream_reader import StreamReader
from rosbags.highlevel import AnyReader, AnyReaderError
from rosbags.interfaces import QosDurability
from rosbags.typesys import get_types_from_msg, get_typestore, Stores

from ship_bags.bag_format import BagError, MCAP_MAGIC, SCENARIO_RECORD

ROSBAGS = 'rosbags'
#: Which topics to read: all (None), a set, or a function of the set of topics the bag has.
Topics = Union[None, set[str], Callable[[set[str]], set[str]]]
FALLBACK = 'mcap stream fallback (rosbags reads only MCAP files that end with their footer)'


@dataclass
class BagContents:
    """Everything read from one bag."""

    path: str                                   #: the storage file (.mcap or .db3)
    metadata: dict                              #: metadata.yaml's bagfile information ({} if none)
    topics: dict[str, str]                      #: topic -> type (pkg/msg/Type)
    latched: set[str]                           #: topics offered transient-local
    messages: list[tuple[str, int, bytes]]      #: (topic, log_time_ns, cdr bytes)
    typestore: Any = None                       #: rosbags typestore for :meth:`decode`
    scenario: dict[str, str] = field(default_factory=dict)
    storage: str = 'mcap'
    reader: str = ROSBAGS                       #: which reader read it
    complete: bool = True                       #: the storage file ended as it should
    problem: str = ''                           #: why it is incomplete
    _by_topic: dict | None = field(default=None, repr=False, compare=False)

    def of(self, topic: str) -> list[tuple[int, bytes]]:
        """Return the (log_time_ns, cdr bytes) of one topic, in reading order."""
        if self._by_topic is None:
            self._by_topic = {}
            for t, log_ns, data in self.messages:
                self._by_topic.setdefault(t, []).append((log_ns, data))
        return self._by_topic.get(topic, [])

    def count(self, topic: str) -> int:
        """Return the number of messages on ``topic``."""
        return len(self.of(topic))

    def decode(self, topic: str) -> Iterator[tuple[int, Any]]:
        """
        Yield (log_time_ns, message) of one topic, deserialized by the typestore.

        A message that cannot be deserialized raises BagError (one line, the topic and the
        message's index named).
        """
        type_name = self.topics[topic]
        for k, (log_ns, data) in enumerate(self.of(topic)):
            try:
                msg = self.typestore.deserialize_cdr(data, type_name)
            except Exception as exc:  # noqa: B902 - any failure is an undecodable payload
                raise BagError('%s: %s message %d (%d bytes) cannot be decoded as %s: %s'
                               % (self.path, topic, k, len(data), type_name,
                                  str(exc).splitlines()[0] if str(exc) else
                                  type(exc).__name__)) from None
            yield log_ns, msg


def closed_cleanly(bag: BagContents) -> bool:
    """Return True when the storage file is complete and metadata.yaml does not say otherwise."""
    custom = bag.metadata.get('custom_data') or {}
    return bag.complete and custom.get('closed_cleanly', 'true') == 'true'


def _metadata(folder: str) -> dict:
    meta_path = os.path.join(folder, 'metadata.yaml')
    if not os.path.isfile(meta_path):
        return {}
    try:
        with open(meta_path, encoding='utf-8') as f:
            doc = yaml.safe_load(f) or {}
    except (yaml.YAMLError, UnicodeDecodeError) as exc:
        raise BagError('%s: metadata.yaml is not valid YAML (%s)'
                       % (folder, str(exc).splitlines()[0])) from None
    info = doc.get('rosbag2_bagfile_information') if isinstance(doc, dict) else None
    if not isinstance(info, dict):
        raise BagError('%s: metadata.yaml has no rosbag2_bagfile_information' % folder)
    return info


def find_storage(path: str) -> tuple[str, str, dict]:
    """Resolve a bag folder or storage file to (storage file, 'mcap' | 'sqlite3', metadata)."""
    if not os.path.exists(path):
        raise BagError('no such bag: %s' % path)
    info: dict = {}
    if os.path.isdir(path):
        info = _metadata(path)
        storage = info.get('storage_identifier')
        if storage not in (None, 'mcap', 'sqlite3'):
            raise BagError('%s: storage %r is not supported (mcap or sqlite3)' % (path, storage))
        files = [os.path.join(path, os.path.basename(p))
                 for p in info.get('relative_file_paths') or []]
        if not files:
            files = sorted(os.path.join(path, f) for f in os.listdir(path)
                           if f.endswith(('.mcap', '.db3')))
        if not files:
            raise BagError('%s: no .mcap or .db3 file in the bag folder' % path)
        if len(files) > 1:
            raise BagError('%s: split bags (%d files) are not supported' % (path, len(files)))
        file = files[0]
        if not os.path.isfile(file):
            raise BagError('%s: listed file %s is missing' % (path, os.path.basename(file)))
    else:
        file = path
    storage = 'sqlite3' if file.endswith('.db3') else 'mcap'
    if storage == 'mcap':
        with open(file, 'rb') as f:
            if f.read(len(MCAP_MAGIC)) != MCAP_MAGIC:
                raise BagError('%s: not an MCAP file' % file)
    return file, storage, info


def _mcap_profile_and_footer(file: str) -> tuple[str | None, bool]:
    """Return the MCAP header's profile (None if the header is cut) and whether it has an end."""
    with open(file, 'rb') as f:
        f.seek(len(MCAP_MAGIC))
        head = f.read(13)
        profile = None
        if len(head) == 13 and head[0] == 0x01:
            n = int.from_bytes(head[9:13], 'little')
            raw = f.read(n)
            if len(raw) == n:
                profile = raw.decode('utf-8', 'replace')
        f.seek(0, os.SEEK_END)
        size = f.tell()
        ended = False
        if size >= 2 * len(MCAP_MAGIC) + 29:
            f.seek(size - len(MCAP_MAGIC) - 29)
            tail = f.read()
            ended = tail[0] == 0x02 and tail[-len(MCAP_MAGIC):] == MCAP_MAGIC
    return profile, ended


def _scenario_record(file: str) -> dict[str, str]:
    """
    Return the bag's scenario record ({} if it has none).

    :raises BagError: the record's bytes are damaged (a flipped bit: not UTF-8)
    """
    try:
        with open(file, 'rb') as f:
            for rec in make_reader(f).iter_metadata():
                if rec.name == SCENARIO_RECORD:
                    return dict(rec.metadata)
    except UnicodeDecodeError as exc:
        raise BagError('%s: the stored metadata (scenario record) is damaged: not UTF-8 text '
                       '(byte 0x%02x)' % (file, exc.object[exc.start])) from None
    return {}


def _typestore(definitions: list[tuple[str, str]]) -> Any:
    """Return a typestore of the (type, ros2msg text) definitions, Jazzy's types otherwise."""
    types: dict = {}
    if definitions:
        for name, text in definitions:
            types.update(get_types_from_msg(text, name))
    else:
        types.update(get_typestore(Stores.ROS2_JAZZY).fielddefs)
    store = get_typestore(Stores.EMPTY)
    store.register(types)
    return store


def _read_rosbags(target: str, out: BagContents, topics: Topics) -> None:
    try:
        with AnyReader([Path(target)],
                       default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
            for c in reader.connections:
                out.topics[c.topic] = c.msgtype
                qos = getattr(c.ext, 'offered_qos_profiles', []) or []
                if any(q.durability == QosDurability.TRANSIENT_LOCAL for q in qos):
                    out.latched.add(c.topic)
            wanted = topics(set(out.topics)) if callable(topics) else topics
            conns = [c for c in reader.connections if wanted is None or c.topic in wanted]
            if conns:
                try:
                    out.messages = [(c.topic, t, bytes(raw))
                                    for c, t, raw in reader.messages(connections=conns)]
                except (AnyReaderError, OSError, ValueError, KeyError):
                    raise
                except Exception as exc:  # noqa: B902 - the decompressor's own error class
                    # A chunk whose bytes were damaged fails in its decompressor (zstd's
                    # ZstdError, lz4's RuntimeError), whose classes rosbags does not wrap.
                    raise BagError('%s: a chunk cannot be read, the file is corrupt (%s: %s)'
                                   % (target, type(exc).__name__,
                                      ' '.join(str(exc).split()))) from None
            out.typestore = reader.typestore
    except (AnyReaderError, OSError, ValueError, KeyError) as exc:
        raise BagError('%s: rosbags cannot read it: %s' % (target, exc)) from None


def _read_fallback(file: str, out: BagContents, topics: Topics) -> None:
    """Read a cut MCAP file up to its last complete chunk with mcap's stream reader."""
    if callable(topics):
        topics = topics(set())     # channels appear as the file goes: ask for any it may need
    schemas: dict[int, Schema] = {}
    wanted: dict[int, str] = {}
    seen_header = False
    with open(file, 'rb') as f:
        try:
            for rec in StreamReader(f, skip_magic=False).records:
                if isinstance(rec, Message):
                    topic = wanted.get(rec.channel_id)
                    if topic is not None:
                        out.messages.append((topic, rec.log_time, bytes(rec.data)))
                elif isinstance(rec, Schema):
                    schemas[rec.id] = rec
                elif isinstance(rec, Channel):
                    sch = schemas.get(rec.schema_id)
                    out.topics[rec.topic] = sch.name if sch else ''
                    if 'transient_local' in rec.metadata.get('offered_qos_profiles', ''):
                        out.latched.add(rec.topic)
                    if topics is None or rec.topic in topics:
                        wanted[rec.id] = rec.topic
                elif isinstance(rec, Header):
                    seen_header = True
                elif isinstance(rec, Metadata) and rec.name == SCENARIO_RECORD:
                    out.scenario = dict(rec.metadata)
        except Exception as exc:  # noqa: B902 - any failure mid-file is where the file was cut
            out.problem = 'the file ends without its footer; read up to the cut (%s: %s)' % (
                type(exc).__name__, str(exc).splitlines()[0] if str(exc) else 'no detail')
    if not seen_header:
        raise BagError('%s: no MCAP header record: nothing to read' % file)
    out.complete = False
    out.problem = out.problem or 'the file ends without its footer'
    out.reader = FALLBACK
    definitions = [(s.name, s.data.decode('utf-8', 'replace')) for s in schemas.values()
                   if s.encoding == 'ros2msg' and s.data]
    try:
        out.typestore = _typestore(definitions)
    except Exception as exc:  # noqa: B902 - a definition rosbags cannot parse
        raise BagError('%s: the stored message definitions cannot be parsed: %s'
                       % (file, exc)) from None


def read_bag(path: str, topics: Topics = None) -> BagContents:
    """
    Read a bag (folder or storage file), or a cut MCAP file up to its last complete chunk.

    ``topics``: the topics whose messages to read (:data:`Topics`); every topic is listed in
    ``topics`` of the result either way.
    """
    file, storage, info = find_storage(path)
    out = BagContents(file, info, {}, set(), [], storage=storage)
    if storage == 'mcap':
        profile, ended = _mcap_profile_and_footer(file)
        if profile is not None and profile != 'ros2':
            raise BagError('%s: MCAP profile is %r, not ros2' % (file, profile))
        if not ended:
            _read_fallback(file, out, topics)
            return out
        out.scenario = _scenario_record(file)
    # rosbags lists a folder's topics from metadata.yaml: one its writer never finished (the
    # first version, without topics) is passed over for the storage file itself.
    clean = (info.get('custom_data') or {}).get('closed_cleanly', 'true') == 'true'
    target = path if os.path.isdir(path) and info and clean else file
    _read_rosbags(target, out, topics)
    return out
