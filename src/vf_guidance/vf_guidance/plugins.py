"""
Guidance laws from other Python packages: the entry-point group ``vf_guidance.laws``.

A package registers a law under a name in its ``pyproject.toml``::

    [project.entry-points."vf_guidance.laws"]
    speed_los = "vf_law_example:law_speed_los"

and, once it is installed, that name is a value of the ``guidance_law`` parameter everywhere
a built-in law's name is (the node, ``compare_laws --laws``, ``convergence --laws``, the
campaign axis ``guidance_law``). The object is a law as the built-ins are
(:data:`vf_guidance.guidance.LawFunction`): ``law(inputs) -> LawResult``.

This module is the one place that looks for them. The entry points are read once per
process, the first time a name that is not a built-in is asked for (or the whole list), and
each is checked before it is offered (a refusal is also warned, :class:`LawPluginWarning`):
it loads, it is callable, it answers a probe (one ship 1 m to starboard of a northbound path
at 0.41 m/s, first evaluation) with a :class:`LawResult` of finite floats, and its name is
neither a built-in law's nor another plugin's. A plugin that fails is not offered; asking for
it gives the reason, naming its distribution (:func:`refusal`). ``examples/vf_law_example``
is a documented example package.
"""

import importlib.metadata
import math
import warnings
from typing import Any, Callable

#: The entry-point group of the guidance laws.
GROUP = 'vf_guidance.laws'


class LawPluginWarning(UserWarning):
    """A plugin law was refused (the message says why and names its distribution)."""


#: (laws by name, refusals by name), read once per process (:func:`reload`).
_FOUND: list[tuple[dict[str, Callable[..., Any]], dict[str, str]]] = []


def _distribution(ep: importlib.metadata.EntryPoint) -> str:
    dist = getattr(ep, 'dist', None)
    return 'distribution %r' % dist.name if dist is not None else 'an unknown distribution'


def _probe(law: Callable[..., Any]) -> str | None:
    """Call a law once on one ship; return why it is not a law (None: it is one)."""
    from vf_guidance.guidance import (GuidanceParams, initial_guidance_state, LawInputs,
                                      LawResult)
    inputs = LawInputs(1.0, 0.0, 0.0, initial_guidance_state(), GuidanceParams(), 0.0,
                       0.0, 1.0, 0.0, 0.41, 0.0, 0.0, 0.0, 0.41)
    try:
        res = law(inputs)
    except Exception as exc:   # noqa: B902 - any failure of foreign code is a refusal
        return 'calling it on one ship raised %s: %s' % (type(exc).__name__, exc)
    if not isinstance(res, LawResult):
        return ('it returned %s, not a vf_guidance.guidance.LawResult'
                % type(res).__name__)
    if not all(isinstance(v, float) and math.isfinite(v) for v in (res.chi_d, res.beta)):
        return ('its chi_d and beta on one ship are not finite floats: %r, %r'
                % (res.chi_d, res.beta))
    return None


def _discover() -> tuple[dict[str, Callable[..., Any]], dict[str, str]]:
    from vf_guidance.guidance import LAWS
    laws: dict[str, Callable[..., Any]] = {}
    refused: dict[str, str] = {}
    owner: dict[str, str] = {}
    for ep in importlib.metadata.entry_points(group=GROUP):
        name, dist = ep.name, _distribution(ep)
        where = 'guidance law %r of %s (entry point %s = %s)' % (name, dist, GROUP, ep.value)
        if name in LAWS:
            refused[name] = '%s: refused, %r is a built-in law' % (where, name)
            continue
        if name in owner:
            refused[name] = ('%s: refused, %s registers %r as well' % (where, owner[name], name))
            laws.pop(name, None)
            continue
        owner[name] = dist
        try:
            obj = ep.load()
        except Exception as exc:   # noqa: B902 - an import error of a foreign package
            refused[name] = '%s: refused, it does not load: %s: %s' % (
                where, type(exc).__name__, exc)
            continue
        why = ('it is a %s, not callable' % type(obj).__name__ if not callable(obj)
               else _probe(obj))
        if why:
            refused[name] = '%s: refused, not a guidance law: %s' % (where, why)
            continue
        laws[name] = obj
    for why in refused.values():    # once per process: the user sees why a name is missing
        warnings.warn(why, LawPluginWarning, stacklevel=3)
    return laws, refused


def _found() -> tuple[dict[str, Callable[..., Any]], dict[str, str]]:
    if not _FOUND:
        _FOUND.append(_discover())
    return _FOUND[0]


def plugin_laws() -> dict[str, Callable[..., Any]]:
    """Return the accepted plugin laws by name (read once per process)."""
    return _found()[0]


def plugin_law_names() -> tuple[str, ...]:
    """Return the names of the accepted plugin laws, sorted."""
    return tuple(sorted(_found()[0]))


def refusal(name: str) -> str | None:
    """Return why the plugin law ``name`` was refused (None: not a refused plugin)."""
    return _found()[1].get(name)


def reload() -> None:
    """Forget what was found: the next question reads the entry points again (tests)."""
    _FOUND.clear()


__all__ = ['GROUP', 'LawPluginWarning', 'plugin_law_names', 'plugin_laws', 'refusal', 'reload']
