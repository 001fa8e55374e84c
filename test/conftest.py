"""
System tests on several pytest-xdist workers (scripts/test.sh: ``-n``, ``--dist loadgroup``).

A module-scoped fixture (a mission run once for a module's tests) must run once, so every
test that uses one of its module's shared fixtures is put in an xdist group named after the
module: xdist sends a group to one worker. The other tests go to whichever worker is free.
Without xdist the marks do nothing.
"""

import pytest


@pytest.hookimpl(tryfirst=True)     # before xdist reads the marks (it names the groups)
def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Group the tests that share a module-scoped fixture (module docstring)."""
    for item in items:
        info = getattr(item, '_fixtureinfo', None)
        module = getattr(item, 'module', None)
        if info is None or module is None:
            continue
        # The module's own fixtures (tmp_path_factory and other built-ins are session-scoped
        # and hold nothing to share).
        shared = [name for name, defs in info.name2fixturedefs.items()
                  if any(d.scope != 'function'
                         and getattr(d.func, '__module__', '') == module.__name__
                         for d in defs)]
        if shared:
            item.add_marker(pytest.mark.xdist_group(name=module.__name__))
