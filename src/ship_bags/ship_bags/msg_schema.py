"""
Message definitions as rosbag2 stores them: the ros2msg schema text and the RIHS01 type hash.

Both come from the interface files the ROS packages install (``share/<pkg>/msg/<Type>.msg``
and ``.json``, found through ``AMENT_PREFIX_PATH`` and the venv's ``share``).
:func:`message_definition` joins the .msg text with its dependencies as rosbag2 does (each
after a line of 80 ``=`` and ``MSG: pkg/Type``); :func:`type_hash` reads the type
description's hash. A definition that is not installed raises BagError.
"""

import json
import os
import re
import sys

from ship_bags.bag_format import BagError

PRIMITIVES = {'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16', 'uint16',
              'int32', 'uint32', 'int64', 'uint64', 'string', 'wstring'}
DELIMITER = '=' * 80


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
