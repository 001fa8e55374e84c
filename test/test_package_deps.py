"""Each package.xml declares what its package's code imports, no more and no less."""

import ast
import os
import sys
import xml.etree.ElementTree as ET

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SRC = os.path.join(ROOT, 'src')
PACKAGES = sorted(p for p in os.listdir(SRC)
                  if os.path.isfile(os.path.join(SRC, p, 'package.xml')))

#: Python module -> rosdep key, for the modules that are not ament packages of their own name.
ROSDEP = {
    'numpy': 'python3-numpy', 'scipy': 'python3-scipy', 'yaml': 'python3-yaml',
    'matplotlib': 'python3-matplotlib', 'psutil': 'python3-psutil', 'mcap': 'python3-mcap',
    'rosbags': 'python3-rosbags', 'dask': 'python3-dask', 'distributed': 'python3-distributed',
    'pyarrow': 'python3-pyarrow', 'pytest': 'python3-pytest',
    'foxglove': 'python3-foxglove-sdk-pip', 'websockets': 'python3-websockets',
    'jax': 'python3-jax-pip',
}
#: Modules that come with the ones declared (rclpy brings its own extensions).
IMPLIED = {'rclpy'}


def imported_modules(folder: str) -> set[str]:
    """Return the top-level modules imported anywhere below ``folder`` (every import statement)."""
    mods = set()
    for dirpath, _dirs, files in os.walk(folder):
        for f in files:
            if not f.endswith('.py'):
                continue
            with open(os.path.join(dirpath, f), encoding='utf-8') as fh:
                tree = ast.parse(fh.read())
            for node in ast.walk(tree):
                if isinstance(node, ast.Import):
                    mods.update(a.name.split('.')[0] for a in node.names)
                elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                    mods.add(node.module.split('.')[0])
    return mods


def dependency_keys(mods: set[str], own: str) -> set[str]:
    """Return the package.xml keys of third-party and ROS modules (stdlib and ``own`` left out)."""
    keys = set()
    for m in mods:
        if m == own or m in sys.stdlib_module_names or m == 'setuptools':
            continue
        keys.add(ROSDEP.get(m, m))
    return keys


def declared(pkg: str, tags: tuple[str, ...]) -> set[str]:
    root = ET.parse(os.path.join(SRC, pkg, 'package.xml')).getroot()
    return {e.text.strip() for t in tags for e in root.findall(t)}


@pytest.mark.parametrize('pkg', PACKAGES)
def test_exec_depends_equal_the_imports_of_the_package(pkg):
    code = dependency_keys(imported_modules(os.path.join(SRC, pkg, pkg)), pkg)
    have = declared(pkg, ('exec_depend', 'depend'))
    assert code - have == set(), 'imported but not declared in %s/package.xml' % pkg
    assert have - code == set(), 'declared in %s/package.xml but not imported' % pkg


@pytest.mark.parametrize('pkg', PACKAGES)
def test_test_depends_cover_the_imports_of_the_tests(pkg):
    tests = os.path.join(SRC, pkg, 'test')
    if not os.path.isdir(tests):
        pytest.skip('no tests')
    local = {f[:-3] for f in os.listdir(tests) if f.endswith('.py')}   # the tests' own helpers
    code = dependency_keys(imported_modules(tests) - local, pkg)
    have = declared(pkg, ('exec_depend', 'depend', 'test_depend'))
    assert code - have == set(), 'test imports not declared in %s/package.xml' % pkg


def test_the_vessel_packages_do_not_pull_in_the_laboratory():
    """A vessel installs the nodes and the bring-up: no Dask, Parquet or plotting with them."""
    lab_only = {'python3-dask', 'python3-distributed', 'python3-pyarrow', 'python3-matplotlib',
                'ship_lab', 'ship_testing'}
    vessel = ['ship_common', 'waypoint_manager', 'vf_guidance', 'heading_autopilot', 'ship_sim',
              'ship_mission', 'ship_bags', 'ship_bringup']
    for pkg in vessel:
        assert declared(pkg, ('exec_depend', 'depend')) & lab_only == set(), pkg
