"""
Where the suite's configuration files are found: the one lookup of ``config/<kind>`` (pure).

The scenario files (``config/scenarios``), the campaign specs (``config/campaigns``) and the
Fast DDS profile (``config/dds``) live in the workspace's top-level ``config/``. A source
checkout finds them there; an install finds them under ``share/ship_bringup/<kind>`` of a
prefix on AMENT_PREFIX_PATH (``ship_bringup`` installs them, see its setup.py).
"""

import os

#: The ament package that installs the workspace's config/ folders under its share/.
CONFIG_PACKAGE = 'ship_bringup'


def source_config_dir(kind: str) -> str | None:
    """Return the source tree's ``config/<kind>`` above this file, or None outside a checkout."""
    here = os.path.dirname(os.path.abspath(__file__))
    for up in range(2, 7):
        cand = os.path.join(here, *(['..'] * up), 'config', kind)
        if os.path.isdir(cand):
            return os.path.normpath(cand)
    return None


def config_dirs(kind: str) -> list[str]:
    """Return the folders that hold ``config/<kind>`` files: the source tree, then installs."""
    dirs = []
    src = source_config_dir(kind)
    if src is not None:
        dirs.append(src)
    for prefix in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep):
        cand = os.path.join(prefix, 'share', CONFIG_PACKAGE, kind)
        if prefix and os.path.isdir(cand) and cand not in dirs:
            dirs.append(cand)
    return dirs


def find_config_file(kind: str, filename: str) -> str | None:
    """Return the first ``<dir>/<filename>`` of :func:`config_dirs` that exists, or None."""
    for d in config_dirs(kind):
        cand = os.path.join(d, filename)
        if os.path.isfile(cand):
            return cand
    return None
