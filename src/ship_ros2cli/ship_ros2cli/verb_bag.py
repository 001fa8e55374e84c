"""``ros2 bag info``: our bags and any rosbag2 MCAP bag, as rosbag2 (Jazzy) prints them."""

import argparse
import os
import time
from typing import Any

import yaml

from ship_ros2cli.graph import VerbError


def _size_text(size: float) -> str:
    units = ('B', 'KiB', 'MiB', 'GiB', 'TiB')
    i = 0
    while size >= 1024 and i < 4:
        size /= 1024.0
        i += 1
    return '%.*f %s' % (0 if i == 0 else 1, size, units[i])


def _time_text(ns: int) -> str:
    sec, frac = divmod(ns, 1_000_000_000)
    return '%s.%09d (%d.%09d)' % (time.strftime('%b %e %Y %H:%M:%S', time.localtime(sec)), frac,
                                  sec, frac)


def bag_summary(path: str) -> dict:
    """Return what ``bag info`` shows of an MCAP bag (folder or file), read from the file."""
    from mcap.reader import make_reader
    files = ([os.path.join(path, f) for f in sorted(os.listdir(path)) if f.endswith('.mcap')]
             if os.path.isdir(path) else [path])
    if not files:
        raise VerbError('No storage could be initialized from the inputs: %s has no .mcap '
                        'file' % path)
    topics: dict[str, dict] = {}
    start, end, size, count = None, None, 0, 0
    distro = ''
    for f in files:
        size += os.path.getsize(f)
        with open(f, 'rb') as fh:
            reader = make_reader(fh)
            try:
                summary = reader.get_summary()
            except Exception as exc:      # noqa: B902 - a cut file has no summary section
                summary = None
                why = exc
            if summary is None or summary.statistics is None:
                raise VerbError('%s: no summary (the bag was not closed cleanly?)%s'
                                % (f, ': %s' % why if summary is None else ''))
            st = summary.statistics
            count += st.message_count
            if st.message_count:
                start = st.message_start_time if start is None else min(start,
                                                                        st.message_start_time)
                end = st.message_end_time if end is None else max(end, st.message_end_time)
            for cid, ch in summary.channels.items():
                schema = summary.schemas.get(ch.schema_id)
                t = topics.setdefault(ch.topic, {'type': schema.name if schema else '',
                                                 'count': 0,
                                                 'format': ch.message_encoding})
                t['count'] += st.channel_message_counts.get(cid, 0)
            for rec in reader.iter_metadata():
                if rec.name == 'rosbag2':
                    distro = rec.metadata.get('ROS_DISTRO', distro)
    meta_path = os.path.join(path, 'metadata.yaml') if os.path.isdir(path) else ''
    if meta_path and os.path.isfile(meta_path):     # rosbag2 keeps the distro there
        with open(meta_path, encoding='utf-8') as f:
            info = (yaml.safe_load(f) or {}).get('rosbag2_bagfile_information', {})
        distro = info.get('ros_distro', distro) or distro
    return {'files': [os.path.basename(f) for f in files], 'size': size, 'storage': 'mcap',
            'distro': distro, 'start': start or 0, 'end': end or 0, 'count': count,
            'topics': topics}


def bag_info(g: Any, args: argparse.Namespace) -> None:
    """``ros2 bag info BAG``, as rosbag2 (Jazzy) prints it."""
    if not os.path.exists(args.bag_path):
        raise VerbError("[ERROR] [ros2bag]: Bag path '%s' does not exist!" % args.bag_path)
    s = bag_summary(args.bag_path)
    pad = ' ' * 19
    dur = s['end'] - s['start']
    lines = ['', 'Files:             ' + ('\n' + pad).join(s['files']),
             'Bag size:          ' + _size_text(s['size']),
             'Storage id:        ' + s['storage'],
             'ROS Distro:        ' + (s['distro'] or 'unknown'),
             'Duration:          %d.%09ds' % divmod(dur, 1_000_000_000),
             'Start:             ' + _time_text(s['start']),
             'End:               ' + _time_text(s['end']),
             'Messages:          %d' % s['count']]
    topic_lines = ['Topic: %s | Type: %s | Count: %d | Serialization Format: %s'
                   % (name, t['type'], t['count'], t['format'])
                   for name, t in sorted(s['topics'].items())]
    lines.append('Topic information: ' + ('\n' + pad).join(topic_lines))
    lines += ['Service:           0', 'Service information: ']
    print('\n'.join(lines))


def add_verbs(cmds: Any, verb: Any) -> None:
    """Add the ``bag`` verbs to the command line (``verb``: :func:`ship_ros2cli.cli.verb`)."""
    bag = cmds.add_parser('bag').add_subparsers(dest='verb', required=True)
    p = verb(bag, 'info', bag_info, graph=False)
    p.add_argument('bag_path')
