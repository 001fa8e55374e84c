#!/usr/bin/env python3
"""
Point the ROS wheels' CMake exports at this machine's Python and numpy headers (idempotent).

Why: the ros-jazzy-* wheels on PyPI were built in a manylinux container, and each interface
package's ``share/<pkg>/cmake/export_<pkg>__rosidl_generator_pyExport.cmake`` names that
container's include folders (``/opt/python/cp311-cp311/include/python3.11`` and its numpy's
``.../numpy/_core/include``) in INTERFACE_INCLUDE_DIRECTORIES. CMake refuses an imported target
that names a folder which does not exist, so building any interface package (src/vf_interfaces,
src/tf2_msgs) against them fails at its generate step. This script rewrites that one line of
those files to the venv's own Python and numpy include folders, and nothing else.

It fails loudly (exit 1, saying what it found) when the wheels no longer look as expected: no
such export file, a file naming the builder's folders in another form, the builder's folders
named in any other CMake file, or an interface package the suite's interfaces need without one.

Usage: scripts/patch_ros_cmake.py PREFIX   (the venv; run by scripts/setup.sh)
"""

import glob
import os
import re
import sys
import sysconfig

#: The wheel builder's prefix, as its CMake exports name it.
BUILDER = '/opt/python/cp311-cp311'
#: The one line each export file has, with the builder's (or, once patched, our) folders.
LINE = re.compile(r'^(  INTERFACE_INCLUDE_DIRECTORIES )"([^"\n]*)"$', re.M)
#: Marker written above the patched line.
MARK = '# include folders set by scripts/patch_ros_cmake.py (the wheel named %s)' % BUILDER
#: Interface packages whose export the suite's interface packages load (they must be found).
NEEDED = ('action_msgs', 'builtin_interfaces', 'geometry_msgs', 'service_msgs', 'std_msgs',
          'unique_identifier_msgs')


class WheelsChanged(Exception):
    """The wheels' CMake files are not as this script knows them."""


def local_includes() -> str:
    """Return ``python;numpy`` include folders of the running interpreter (the venv's)."""
    import numpy
    py = sysconfig.get_paths()['include']
    if not os.path.isfile(os.path.join(py, 'Python.h')):
        raise WheelsChanged('no Python.h in %s: the interpreter has no development headers'
                            % py)
    return '%s;%s' % (py, numpy.get_include())


def builder_value(text: str) -> bool:
    """Return True when ``text`` is the builder's ``python;numpy`` include list."""
    parts = text.split(';')
    return (len(parts) == 2 and parts[0] == BUILDER + '/include/python3.11'
            and parts[1].startswith(BUILDER + '/lib/python3.11/site-packages/numpy/')
            and parts[1].endswith('/include'))


def patch_text(text: str, want: str, path: str) -> str:
    """Return ``text`` with its include line set to ``want`` (unchanged when it is)."""
    lines = LINE.findall(text)
    if len(lines) != 1:
        raise WheelsChanged('%s: %d INTERFACE_INCLUDE_DIRECTORIES lines, expected 1'
                            % (path, len(lines)))
    value = lines[0][1]
    patched = MARK in text
    if not patched and not builder_value(value):
        raise WheelsChanged("%s: include folders %r are not the wheel builder's" % (path, value))
    if value == want:
        return text
    new = LINE.sub(lambda m: m.group(1) + '"%s"' % want, text)
    return new if patched else new.replace(lines[0][0], MARK + '\n' + lines[0][0], 1)


def patch_prefix(prefix: str) -> tuple[int, int]:
    """Patch the export files under ``prefix``; return (files found, files changed)."""
    want = local_includes()
    files = sorted(glob.glob(os.path.join(
        prefix, 'share', '*', 'cmake', 'export_*__rosidl_generator_pyExport.cmake')))
    if not files:
        raise WheelsChanged('no share/*/cmake/export_*__rosidl_generator_pyExport.cmake under %s'
                            % prefix)
    found = {os.path.basename(os.path.dirname(os.path.dirname(f))) for f in files}
    missing = [p for p in NEEDED if p not in found]
    if missing:
        raise WheelsChanged('no rosidl_generator_py export for %s under %s'
                            % (', '.join(missing), prefix))
    stray = [f for f in glob.glob(os.path.join(prefix, 'share', '*', 'cmake', '*.cmake'))
             if f not in files and BUILDER in open(f, encoding='utf-8').read()]
    if stray:
        raise WheelsChanged("the wheel builder's %s is named in other CMake files too: %s"
                            % (BUILDER, ', '.join(sorted(stray))))
    changed = 0
    for path in files:
        with open(path, encoding='utf-8') as f:
            text = f.read()
        new = patch_text(text, want, path)
        if new != text:
            tmp = path + '.patching'
            with open(tmp, 'w', encoding='utf-8') as f:
                f.write(new)
            os.replace(tmp, path)     # a concurrent reader sees the old or the new file
            changed += 1
    return len(files), changed


def main(argv: list[str]) -> int:
    """Patch the prefix given (default: sys.prefix); print one line."""
    prefix = argv[1] if len(argv) > 1 else sys.prefix
    try:
        found, changed = patch_prefix(prefix)
    except WheelsChanged as exc:
        print('patch_ros_cmake: the ROS wheels changed, fix scripts/patch_ros_cmake.py: %s'
              % exc, file=sys.stderr)
        return 1
    print('patch_ros_cmake: %d export files, %d patched now' % (found, changed))
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv))
