"""Each package.xml declares what its package's code imports, no more and no less."""

import ast
import os
import re
import sys
import xml.etree.ElementTree as ET

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SRC = os.path.join(ROOT, 'src')
# The Python packages (the interface packages, ament_cmake, import nothing: their package.xml
# names what rosidl generates from).
PACKAGES = sorted(p for p in os.listdir(SRC)
                  if os.path.isfile(os.path.join(SRC, p, 'setup.py')))

#: Python module -> rosdep key, for the modules that are not ament packages of their own name.
ROSDEP = {
    'numpy': 'python3-numpy', 'scipy': 'python3-scipy', 'yaml': 'python3-yaml',
    'matplotlib': 'python3-matplotlib', 'psutil': 'python3-psutil', 'mcap': 'python3-mcap',
    'rosbags': 'python3-rosbags', 'dask': 'python3-dask', 'distributed': 'python3-distributed',
    'pyarrow': 'python3-pyarrow', 'pytest': 'python3-pytest',
    'foxglove': 'python3-foxglove-sdk-pip', 'websockets': 'python3-websockets',
    'jax': 'python3-jax-pip', 'pymap3d': 'python3-pymap3d-pip',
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


#: The pure packages (no rclpy, no message types) and the pure modules of the others: their
#: import closure must not hold rclpy (a Dask worker of a campaign loads no DDS).
PURE_PACKAGES = ('ship_common', 'ship_mission')
#: Modules of other packages that are pure: every module of the node packages but the node,
#: and the laboratory's studies.
PURE_MODULES = ('ship_lab.compare_laws', 'ship_lab.convergence', 'ship_lab.campaign')
NODE_PACKAGES = ('ship_sim', 'waypoint_manager', 'vf_guidance', 'heading_autopilot')


def test_the_pure_import_closure_holds_no_rclpy():
    """Import every pure module, load a scenario and run a short mission: no rclpy."""
    code = '\n'.join([
        'import importlib, pkgutil, sys',
        'names = []',
        'for p in %r:' % (PURE_PACKAGES + NODE_PACKAGES,),
        '    pkg = importlib.import_module(p)',
        '    names += [m.name for m in pkgutil.iter_modules(pkg.__path__, p + ".")',
        '              if p in %r or m.name != p + ".node"]' % (PURE_PACKAGES,),
        'names += %r' % (PURE_MODULES,),
        'for n in names:',
        '    importlib.import_module(n)',
        'from ship_mission.closed_loop import run_batch',
        'from ship_mission.suite_config import load_config',
        'run_batch(load_config("paper_straight"), time_limit=5.0)',
        'print(len(names), sorted(m for m in sys.modules if m.split(".")[0] == "rclpy"))',
    ])
    import subprocess
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 0, out.stderr
    count, loaded = out.stdout.split(' ', 1)
    assert int(count) > 30, out.stdout
    assert loaded.strip() == '[]', out.stdout


#: What a bag package must not import: the cores and the mission (the replay of the laws over a
#: bag is the laboratory's, ship_lab.replay).
NOT_FOR_BAGS = ('vf_guidance', 'heading_autopilot', 'waypoint_manager', 'ship_sim',
                'ship_mission')


def test_the_bag_package_imports_no_core_and_not_the_mission():
    mods = imported_modules(os.path.join(SRC, 'ship_bags', 'ship_bags'))
    assert mods & set(NOT_FOR_BAGS) == set()


#: A token that may abbreviate a commit: 7 to 40 hex digits, with a digit and a letter in it
#: (so that neither a number nor a word like ``deadbeef`` alone is taken for one).
HEX_TOKEN = re.compile(r'(?<![0-9A-Za-z_])(?=[0-9a-fA-F]*[0-9])(?=[0-9a-fA-F]*[a-fA-F])'
                       r'[0-9a-fA-F]{7,40}(?![0-9A-Za-z_])')


def installed_sources() -> list[str]:
    """Return every non-test file of the packages under src/ (what an install carries)."""
    out = []
    for pkg in PACKAGES:
        for dirpath, dirs, files in os.walk(os.path.join(SRC, pkg)):
            dirs[:] = [d for d in dirs if d != 'test' and not d.startswith('.')
                       and d != '__pycache__']
            out += [os.path.join(dirpath, f) for f in files]
    return sorted(out)


def test_nothing_installed_names_a_commit_of_this_repository():
    """A commit id belongs in the history and the developer tools (tools/), not in a package."""
    if not os.path.isdir(os.path.join(ROOT, '.git')) and not os.path.isfile(
            os.path.join(ROOT, '.git')):
        pytest.skip('no git checkout')
    import subprocess
    log = subprocess.run(['git', '-C', ROOT, 'log', '--all', '--format=%h %H'],
                         capture_output=True, text=True, timeout=60)
    if log.returncode != 0:
        pytest.skip('no git history: %s' % log.stderr.strip())
    known = set(log.stdout.split())
    tokens: dict[str, set[str]] = {}
    for path in installed_sources():
        with open(path, encoding='utf-8', errors='replace') as f:
            for tok in HEX_TOKEN.findall(f.read()):
                tokens.setdefault(tok.lower(), set()).add(os.path.relpath(path, ROOT))
    named = {}
    for tok, where in sorted(tokens.items()):
        hit = any(k.startswith(tok) for k in known)
        if not hit:
            hit = subprocess.run(['git', '-C', ROOT, 'rev-parse', '--verify', '--quiet',
                                  tok + '^{commit}'], capture_output=True,
                                 timeout=30).returncode == 0
        if hit:
            named[tok] = sorted(where)
    assert named == {}, 'commits of this repository named in installed files: %s' % named
