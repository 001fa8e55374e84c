"""
Scenario files: ROS 2 parameter files (``node_name: ros__parameters:``) with ``/**`` shared keys.

The same file configures the nodes (``--ros-args --params-file``) and the in-process runner.
It is read as the nodes' parameter parser (rcl) reads it where YAML 1.1 and rcl differ: ``1e7``
and ``1.0e7`` are numbers (PyYAML alone makes them strings). A key given twice in one mapping
is an error, and so is a section or key that no node reads (:func:`check_keys`).
"""

import difflib
import os
from typing import Any, Collection, Mapping

import yaml

from ship_common.params import FLOAT_EXPONENT
from ship_common.resources import config_dirs

SHARED_KEY = '/**'


class _ScenarioLoader(yaml.SafeLoader):
    """SafeLoader with YAML 1.2 exponent floats and duplicate keys refused."""

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict:
        """Build a mapping; a key given twice is an error (PyYAML keeps the last silently)."""
        seen: set[Any] = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)
            if key in seen:
                raise yaml.YAMLError('line %d: key %r given twice'
                                     % (key_node.start_mark.line + 1, key))
            seen.add(key)
        return super().construct_mapping(node, deep=deep)


_ScenarioLoader.add_implicit_resolver('tag:yaml.org,2002:float', FLOAT_EXPONENT,
                                      list('-+0123456789.'))


def read_yaml(stream: Any) -> Any:
    """
    Parse YAML text or a file as scenario files are read (campaign specs too).

    YAML 1.2 exponent floats (``1e7``, ``2e2``), a key given twice in a mapping refused.

    :raises yaml.YAMLError: not YAML, or a duplicate key
    """
    return yaml.load(stream, Loader=_ScenarioLoader)


class ScenarioError(ValueError):
    """A scenario file could not be found or read."""


def scenario_dirs() -> list[str]:
    """Folders searched for ``<name>.yaml``: $VF_SCENARIO_PATH, the source tree, the install."""
    dirs = [d for d in os.environ.get('VF_SCENARIO_PATH', '').split(os.pathsep) if d]
    return dirs + config_dirs('scenarios')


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
            doc = read_yaml(f)
    except UnicodeDecodeError as exc:
        raise ScenarioError('cannot read scenario %s: not UTF-8 text (byte 0x%02x at offset %d)'
                            % (path, exc.object[exc.start], exc.start)) from None
    except yaml.YAMLError as exc:
        raise ScenarioError('cannot read scenario %s: %s'
                            % (path, ' '.join(str(exc).split()))) from None
    except OSError as exc:
        raise ScenarioError('cannot read scenario %s: %s' % (path, exc.strerror)) from None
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


def _hint(name: str, candidates: Collection[str]) -> str:
    close = difflib.get_close_matches(name, sorted(candidates), n=1)
    return ' (did you mean %s?)' % close[0] if close else ''


def check_keys(scenario: Mapping[str, Mapping[str, Any]], known: Mapping[str, Collection[str]],
               path: str) -> None:
    """
    Refuse a section or key that nothing reads; raise ScenarioError naming it.

    :param known: section name -> the parameter names read from it. Keys of the shared
        ``/**`` section must be read by at least one section.
    """
    every = set().union(*known.values()) if known else set()
    for section, values in scenario.items():
        if section != SHARED_KEY and section not in known:
            raise ScenarioError('scenario %s: unknown section %r%s; sections are %s'
                                % (path, section, _hint(section, known),
                                   ', '.join(sorted(known))))
        names = every if section == SHARED_KEY else set(known[section])
        for key in values:
            if key not in names:
                raise ScenarioError('scenario %s: %s.%s is not a parameter of %s%s'
                                    % (path, section, key,
                                       'any node' if section == SHARED_KEY else section,
                                       _hint(str(key), names)))


def write_scenario(scenario: Mapping[str, Mapping[str, Any]], path: str) -> None:
    """Write ``{section: {param: value}}`` as a ROS 2 parameter file (``ros__parameters``)."""
    doc = {section: {'ros__parameters': dict(values)} for section, values in scenario.items()}
    with open(path, 'w', encoding='utf-8') as f:
        yaml.safe_dump(doc, f, default_flow_style=False, sort_keys=False, width=1000)
