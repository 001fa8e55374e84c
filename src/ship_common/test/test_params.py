"""Unit tests of the parameter specs: NaN and inf refused, ranges, types, names in errors."""

from dataclasses import dataclass

import pytest

from ship_common.params import (coerce, from_mapping, number_from_text, ParameterError, param,
                                spec_of, validate_fields)


@dataclass(frozen=True)
class Demo:
    gain: float = param(1.0, 'A gain', '1/s', 0.0, 10.0, low_open=True)
    mode: str = param('a', 'A mode', choices=('a', 'b'))
    flag: bool = param(True, 'A flag')
    points: tuple = param((1.0, 2.0), 'Points', 'm', -5.0, 5.0, min_length=2)
    count: int = param(3, 'A count', '1', 1, 9)

    def __post_init__(self):
        validate_fields(self)


@pytest.mark.parametrize('kwargs, match', [
    ({'gain': float('nan')}, 'gain: must be finite'),
    ({'gain': float('inf')}, 'gain: must be finite'),
    ({'gain': 0.0}, r'gain: must be > 0'),
    ({'gain': 10.5}, r'gain: must be <= 10'),
    ({'gain': 'x'}, 'gain: must be a number'),
    ({'gain': True}, 'gain: must be a number'),
    ({'mode': 'c'}, "mode: must be one of a, b, got 'c'"),
    ({'flag': 1}, 'flag: must be true or false'),
    ({'points': (1.0,)}, 'points: needs at least 2 values'),
    ({'points': (1.0, float('nan'))}, r'points\[1\]: must be finite'),
    ({'points': (1.0, 6.0)}, r'points\[1\]: must be <= 5'),
    ({'count': 2.5}, 'count: must be a whole number'),
])
def test_bad_values_are_refused_with_the_name(kwargs, match):
    with pytest.raises(ParameterError, match=match) as info:
        Demo(**kwargs)
    assert info.value.name.split('[')[0] == next(iter(kwargs))


def test_good_values_pass_and_mapping_takes_known_keys():
    d = from_mapping(Demo, {'gain': 2.0, 'points': [0.0, 1.0, 2.0], 'other': 1})
    assert d.gain == 2.0 and d.points == (0.0, 1.0, 2.0)
    with pytest.raises(ParameterError, match='other: unknown parameter'):
        from_mapping(Demo, {'other': 1}, strict=True)


def test_spec_text_has_unit_and_range():
    assert spec_of(Demo, 'gain').text() == 'A gain [1/s], range (0, 10]'
    assert spec_of(Demo, 'mode').text() == 'A mode, one of: a, b'


@pytest.mark.parametrize('value, default, expected', [
    (6, 6.5, 6.0),                   # delta: 6 in a scenario is 6.0
    (3.0, 3, 3),                     # a whole float for an integer parameter
    (2.5, 3, 2.5),                   # left for check_value to refuse
    ([1, 2.5], (0.0,), (1.0, 2.5)),
    (True, 1.0, True),               # a bool is not a number
    ('x', 1.0, 'x'),
])
def test_coerce_takes_whole_numbers_in_the_parameter_type(value, default, expected):
    got = coerce(value, default)
    assert got == expected and type(got) is type(expected)


def test_integers_for_float_fields_are_floats_after_from_mapping():
    d = from_mapping(Demo, {'gain': 2, 'points': [1, 2], 'count': 4.0})
    assert type(d.gain) is float and d.points == (1.0, 2.0) and type(d.points[0]) is float
    assert type(d.count) is int


@pytest.mark.parametrize('text, match', [
    ('nan', 'must be finite'), ('inf', 'must be finite'), ('-1', r'must be > 0, got -1'),
    ('11', 'must be <= 10'), ('abc', "must be a number, got 'abc'"),
])
def test_number_from_text_checks_a_command_line_value(text, match):
    with pytest.raises(ParameterError, match=match):
        number_from_text('--gain', text, spec_of(Demo, 'gain'))
    assert number_from_text('--gain', '2.5', spec_of(Demo, 'gain')) == 2.5


def test_read_only_is_in_the_spec_and_its_text():
    @dataclass(frozen=True)
    class Fixed:
        period: float = param(0.1, 'A period', 's', 0.0, 1.0, read_only=True)

    assert spec_of(Fixed, 'period').read_only and not spec_of(Demo, 'gain').read_only
    assert spec_of(Fixed, 'period').text().endswith('; read-only: applied at start-up only')
