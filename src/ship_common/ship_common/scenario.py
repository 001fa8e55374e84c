"""
Scenario files: ROS 2 parameter files (``node_name: ros__parameters:``) with ``/**`` shared keys.

The same file configures the nodes (``--ros-args --params-file``) and the in-process runner.
"""

import os
from typing import Any

import yaml

SHARED_KEY = '/**'


class ScenarioError(ValueError):
    """A scenario file could not be found or read."""


def scenario_dirs() -> list[str]:
    """Folders searched for ``<name>.yaml``: $VF_SCENARIO_PATH, the source tree, the install."""
    dirs = [d for d in os.environ.get('VF_SCENARIO_PATH', '').split(os.pathsep) if d]
    here = os.path.dirname(os.path.abspath(__file__))
    for up in range(2, 7):
        cand = os.path.join(here, *(['..'] * up), 'config', 'scenarios')
        if os.path.isdir(cand):
            dirs.append(os.path.normpath(cand))
            break
    for prefix in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep):
        cand = os.path.join(prefix, 'share', 'mission_tools', 'scenarios')
        if prefix and os.path.isdir(cand):
            dirs.append(cand)
    return dirs


def resolve_scenario(name_or_path: str) -> str:
    """Return the path of a scenario given as a file path or as a name in the scenario dirs."""
    if os.path.isfile(name_or_path):
        return os.path.abspath(name_or_path)
    name = name_or_path[:-5] if name_or_path.endswith('.yaml') else name_or_path
    for d in scenario_dirs():
        cand = os.path.join(d, name + '.yaml')
        if os.path.isfile(cand):
            return cand
    raise ScenarioError('scenario %r not found (looked in: %s)'
                        % (name_or_path, ', '.join(scenario_dirs()) or 'nowhere'))


def load_scenario(name_or_path: str) -> dict[str, dict[str, Any]]:
    """Load a scenario file; return {node_name: {param: value}}, shared keys under '/**'."""
    path = resolve_scenario(name_or_path)
    try:
        with open(path, encoding='utf-8') as f:
            doc = yaml.safe_load(f)
    except (OSError, yaml.YAMLError) as exc:
        raise ScenarioError('cannot read scenario %s: %s' % (path, exc)) from exc
    if not isinstance(doc, dict):
        raise ScenarioError('scenario %s: top level must be a mapping of node names' % path)
    out: dict[str, dict[str, Any]] = {}
    for node, body in doc.items():
        if not isinstance(body, dict) or not isinstance(body.get('ros__parameters'), dict):
            raise ScenarioError('scenario %s: %r needs a ros__parameters mapping' % (path, node))
        out[str(node)] = dict(body['ros__parameters'])
    return out


def node_parameters(scenario: dict[str, dict[str, Any]], node: str) -> dict[str, Any]:
    """Parameters a node named ``node`` receives: the shared ``/**`` keys, then its own."""
    merged = dict(scenario.get(SHARED_KEY, {}))
    merged.update(scenario.get(node, {}))
    return merged
