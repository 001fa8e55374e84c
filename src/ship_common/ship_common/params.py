"""
Parameter specifications shared by the cores and the nodes (no rclpy here).

A core's parameters are a frozen dataclass whose fields are made with :func:`param`. The field
metadata (description, unit, range, choices) is the single source from which

* the core validates itself (:func:`validate_fields`, called from ``__post_init__``), and
* the node declares its ROS parameters with descriptors and refuses bad values
  (:mod:`ship_ros.node_support`).

Ranges are inclusive unless ``low_open``/``high_open`` is set. NaN and inf are always refused.
A whole number is taken for a float parameter (and a whole float for an integer one), so
``delta: 6`` in a scenario means 6.0 (:func:`coerce`). ``read_only`` marks a parameter that a
node reads once at start-up: its ROS parameter is declared read-only, so a run-time change is
refused instead of being accepted and ignored.
"""

import array
import dataclasses
import math
import re
from dataclasses import dataclass
from typing import Any, Callable, Iterator, Sequence, TypeVar

T = TypeVar('T')

#: YAML 1.2 floats that YAML 1.1 (PyYAML, ros2cli's ``param set``) leaves as strings: an
#: exponent without a dot or without a sign (``1e7``, ``1.0e7``).
FLOAT_EXPONENT = re.compile(r"""^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$""")

#: What a list parameter may arrive as: rclpy hands a double array from the parameter service
#: (or a params file) over as ``array('d', ...)``.
SEQUENCES = (list, tuple, array.array)


class ParameterError(ValueError):
    """A parameter value was refused; ``name`` is the offending parameter."""

    def __init__(self, name: str, reason: str, where: str = '') -> None:
        """``where``: the file and section the value came from, e.g. 'scenario F: ship_sim'."""
        super().__init__('%s%s: %s' % ('%s.' % where if where else '', name, reason))
        self.name = name
        self.reason = reason
        self.where = where


class OpenChoices(Sequence[str]):
    """
    The choices of a parameter: fixed names, then those ``more()`` finds at run time.

    For a parameter whose values may come from outside the project (the guidance laws that
    plugins register): ``fixed`` are the project's own (what the generated docs list),
    ``more`` is called only when a value is not among them or the whole list is asked for
    (so a look-up of a fixed name costs nothing), and ``refusal(value)``, when given, says why
    a value that ``more`` left out was refused (e.g. a plugin that is not a law).
    """

    def __init__(self, fixed: Sequence[str], more: Callable[[], Sequence[str]],
                 refusal: Callable[[str], str | None] | None = None) -> None:
        self.fixed = tuple(fixed)
        self._more = more
        self._refusal = refusal

    def _all(self) -> tuple[str, ...]:
        return self.fixed + tuple(m for m in self._more() if m not in self.fixed)

    def __contains__(self, value: object) -> bool:
        """Tell whether ``value`` is a fixed name or one found at run time."""
        return value in self.fixed or value in self._more()

    def __iter__(self) -> Iterator[str]:
        """Iterate over the fixed names, then those found at run time."""
        return iter(self._all())

    def __bool__(self) -> bool:
        """Tell whether there are choices (the fixed ones; asks ``more`` nothing)."""
        return bool(self.fixed)

    def __len__(self) -> int:
        """Count the names, fixed and found."""
        return len(self._all())

    def __getitem__(self, i: Any) -> Any:
        """Index the names, fixed first."""
        return self._all()[i]

    def __repr__(self) -> str:
        """Name the fixed choices."""
        return 'OpenChoices(%r, ...)' % (self.fixed,)

    def refusal(self, value: str) -> str | None:
        """Why ``value`` was refused beyond not being a choice (None: no more to say)."""
        return self._refusal(value) if self._refusal is not None else None


def fixed_choices(choices: Sequence[str] | None) -> tuple[str, ...] | None:
    """Return the choices that do not depend on what is installed (all of a plain tuple)."""
    if isinstance(choices, OpenChoices):
        return choices.fixed
    return None if choices is None else tuple(choices)


@dataclass(frozen=True)
class Spec:
    """What a parameter means and which values it takes."""

    description: str
    unit: str = ''
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    choices: Sequence[str] | None = None   #: a tuple, or :class:`OpenChoices`
    min_length: int = 0
    read_only: bool = False
    max_length: int = 0     #: most values of a list parameter (0: no bound)

    def text(self) -> str:
        """Human-readable description with unit and range, for ParameterDescriptor."""
        out = self.description
        if self.unit:
            out += ' [%s]' % self.unit
        if self.low is not None or self.high is not None:
            lo = '-inf' if self.low is None else '%g' % self.low
            hi = 'inf' if self.high is None else '%g' % self.high
            opening = '(' if self.low_open else '['
            closing = ')' if self.high_open else ']'
            out += ', range %s%s, %s%s' % (opening, lo, hi, closing)
        if self.choices:
            out += ', one of: ' + ', '.join(self.choices)
        if self.max_length:
            out += ', at most %d values' % self.max_length
        if self.read_only:
            out += '; read-only: applied at start-up only'
        return out


def param(default: Any, description: str, unit: str = '', low: float | None = None,
          high: float | None = None, *, low_open: bool = False, high_open: bool = False,
          choices: Sequence[str] | None = None, min_length: int = 0,
          read_only: bool = False, max_length: int = 0) -> Any:
    """
    Make a dataclass field carrying a :class:`Spec`.

    :param read_only: the node applies the value only at start-up (declared read-only)
    :param max_length: a list parameter takes at most this many values (0: no bound)
    """
    if not isinstance(choices, OpenChoices):
        choices = tuple(choices) if choices else None
    spec = Spec(description, unit, low, high, low_open, high_open, choices, min_length,
                read_only, max_length)
    if isinstance(default, (list, tuple)):
        default = tuple(default)
    return dataclasses.field(default=default, metadata={'spec': spec})


def spec_of(cls: type, name: str) -> Spec:
    """Return the :class:`Spec` of field ``name`` of a params dataclass."""
    for f in dataclasses.fields(cls):
        if f.name == name:
            return f.metadata['spec']
    raise KeyError(name)


def coerce(value: Any, default: Any) -> Any:
    """
    Return ``value`` in the type of ``default`` where that loses nothing, else unchanged.

    An int for a float parameter becomes a float (``6`` -> ``6.0``), a whole float for an int
    parameter an int, a list for a tuple parameter a tuple (its ints floats), and a number in
    exponent form given as a string (``'1e7'``: YAML 1.1 reads it so) a number. Anything else is
    left for :func:`check_value` to refuse with a reason.
    """
    if isinstance(value, bool) or isinstance(default, bool):
        return value
    if (isinstance(default, (int, float)) and isinstance(value, str)
            and FLOAT_EXPONENT.match(value.strip())):
        return coerce(float(value.strip().replace('_', '')), default)
    if isinstance(default, float) and isinstance(value, int):
        return float(value)
    if (isinstance(default, int) and isinstance(value, float) and math.isfinite(value)
            and value.is_integer()):
        return int(value)
    if isinstance(default, tuple) and isinstance(value, SEQUENCES):
        return tuple(float(v) if isinstance(v, int) and not isinstance(v, bool) else v
                     for v in value)
    return value


def number_from_text(name: str, text: str, spec: Spec) -> float:
    """Parse a number given as text (a command-line value) and check it against ``spec``."""
    try:
        value = float(text)
    except ValueError:
        raise ParameterError(name, 'must be a number, got %r' % (text,)) from None
    return check_number(name, value, spec)


def check_number(name: str, value: Any, spec: Spec) -> float:
    """Check one numeric value against its spec; return it as float or raise ParameterError."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterError(name, 'must be a number, got %r' % (value,))
    v = float(value)
    if not math.isfinite(v):
        raise ParameterError(name, 'must be finite, got %r' % (value,))
    if spec.low is not None:
        if spec.low_open and not v > spec.low:
            raise ParameterError(name, 'must be > %g, got %g' % (spec.low, v))
        if not spec.low_open and not v >= spec.low:
            raise ParameterError(name, 'must be >= %g, got %g' % (spec.low, v))
    if spec.high is not None:
        if spec.high_open and not v < spec.high:
            raise ParameterError(name, 'must be < %g, got %g' % (spec.high, v))
        if not spec.high_open and not v <= spec.high:
            raise ParameterError(name, 'must be <= %g, got %g' % (spec.high, v))
    return v


def check_value(name: str, value: Any, default: Any, spec: Spec) -> None:
    """Check a value against the type of its default and its spec; raise ParameterError."""
    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise ParameterError(name, 'must be true or false, got %r' % (value,))
    elif isinstance(default, (int, float)):
        check_number(name, value, spec)
        if isinstance(default, int) and not float(value).is_integer():
            raise ParameterError(name, 'must be a whole number, got %r' % (value,))
    elif isinstance(default, str):
        if not isinstance(value, str):
            raise ParameterError(name, 'must be a string, got %r' % (value,))
        if spec.choices and value not in spec.choices:
            why = (spec.choices.refusal(value) if isinstance(spec.choices, OpenChoices)
                   else None)
            raise ParameterError(name, why or 'must be one of %s, got %r'
                                 % (', '.join(spec.choices), value))
    elif isinstance(default, tuple):
        if not isinstance(value, SEQUENCES):
            raise ParameterError(name, 'must be a list of numbers, got %r' % (value,))
        if spec.max_length and len(value) > spec.max_length:
            raise ParameterError(name, 'takes at most %d values, got %d'
                                 % (spec.max_length, len(value)))
        if len(value) < spec.min_length:
            raise ParameterError(name, 'needs at least %d values, got %d'
                                 % (spec.min_length, len(value)))
        for i, item in enumerate(value):
            check_number('%s[%d]' % (name, i), item, spec)


def validate_fields(obj: Any) -> None:
    """Validate every field of a params dataclass against its :class:`Spec`."""
    for f in dataclasses.fields(obj):
        spec = f.metadata.get('spec')
        if spec is not None:
            check_value(f.name, getattr(obj, f.name), f.default, spec)


def from_mapping(cls: type[T], values: dict[str, Any], *, strict: bool = False) -> T:
    """
    Build a params dataclass from a mapping, taking the keys that are its fields.

    :param strict: refuse keys that are not fields (with ParameterError naming the key)
    """
    names = {f.name for f in dataclasses.fields(cls)}
    if strict:
        for key in values:
            if key not in names:
                raise ParameterError(key, 'unknown parameter of %s' % cls.__name__)
    defaults = {f.name: f.default for f in dataclasses.fields(cls)}
    kwargs = {key: coerce(values[key], defaults[key]) for key in names & set(values)}
    return cls(**kwargs)
