"""
Ship files (``config/ships/NAME.yaml``): one hull as data, validated at the edge (pure).

A ship file holds a hull's particulars, its plant (``model_variant``: ``mmg`` with an ``mmg``
section of coefficients, or the paper's Abkowitz ``literal``/``consistent`` model), the
actuator limits, the wind data, the autopilot gains that suit it, the speeds it is run at and
the sources of all of these (docs/ships.md). Lengths of the ``particulars`` are those of the
model the coefficients belong to [m]; the plant is that model Froude-scaled to
``full_scale_lpp_m / scale``.

:func:`load_ship` reads and checks a file: an unknown section or key is refused with the
nearest known one (did you mean), a number out of its range or a missing key names the file
and the key. :func:`scenario_values` is what a scenario takes of a ship (the ``ship_sim`` and
``heading_autopilot`` parameters it sets); :func:`hull_of` the :class:`ship_sim.mmg.MmgHull`
the plant integrates.
"""

import difflib
import functools
import math
import os
from dataclasses import dataclass
from typing import Any, Mapping

import yaml

from ship_common.resources import config_dirs
from ship_common.scenario import read_yaml
from ship_sim.mmg import MmgHull

INF = math.inf


class ShipFileError(ValueError):
    """A ship file could not be found, read or accepted (the message names file and key)."""


def _num(low: float, high: float, low_open: bool = False) -> tuple:
    return ('num', low, high, low_open)


#: Every section and key a ship file may hold: (kind, ...) per key; ``req`` marks the required.
SCHEMA: dict[str, dict[str, tuple]] = {
    '': {'name': ('str',), 'title': ('str',),
         'model_variant': ('choice', 'mmg', 'literal', 'consistent'),
         'sources': ('map',), 'particulars': ('section',), 'mmg': ('section',),
         'abkowitz': ('section',), 'actuators': ('section',), 'wind': ('section',),
         'autopilot': ('section',), 'speeds': ('section',)},
    'particulars': {
        'lpp_m': _num(0.0, 1000.0, True), 'full_scale_lpp_m': _num(0.0, 1000.0, True),
        'scale': _num(1.0, 1000.0), 'breadth_m': _num(0.0, 200.0, True),
        'draft_m': _num(0.0, 100.0, True), 'propeller_diameter_m': _num(0.0, 50.0, True),
        'rudder_area_m2': _num(0.0, 1000.0, True), 'rudder_aspect_ratio': _num(0.0, 10.0, True),
        'rudder_height_m': _num(0.0, 50.0, True), 'mass_prime': _num(0.0, 10.0, True),
        'displacement_m3': _num(0.0, 1e6, True), 'x_g_L': _num(-0.5, 0.5),
        'x_g_m': _num(-100.0, 100.0), 'block_coefficient': _num(0.0, 1.0, True)},
    'mmg': {
        'hull_form': ('choice', 'crossflow', 'polynomial'), 'm_x': _num(0.0, 1.0),
        'm_y': _num(0.0, 2.0), 'I_zG_plus_J_z': _num(0.0, 1.0, True), 'k_zz_L': _num(0.0, 1.0),
        'J_z': _num(0.0, 1.0),
        'X_0F': _num(-1.0, 0.0), 'X_0A': _num(-1.0, 0.0), 'R_0': _num(0.0, 1.0),
        'X_vr': _num(-5.0, 5.0), 'X_vv': _num(-5.0, 5.0), 'X_rr': _num(-5.0, 5.0),
        'X_vvvv': _num(-5.0, 5.0), 'Y_v': _num(-5.0, 5.0), 'Y_r': _num(-5.0, 5.0),
        'Y_vvv': _num(-5.0, 5.0), 'Y_vvr': _num(-5.0, 5.0), 'Y_vrr': _num(-5.0, 5.0),
        'Y_rrr': _num(-5.0, 5.0), 'N_v': _num(-5.0, 5.0), 'N_r': _num(-5.0, 5.0),
        'N_vvv': _num(-5.0, 5.0), 'N_vvr': _num(-5.0, 5.0), 'N_vrr': _num(-5.0, 5.0),
        'N_rrr': _num(-5.0, 5.0), 'C_D': _num(0.0, 5.0), 'C_rY': _num(0.0, 10.0),
        'C_rN': _num(0.0, 10.0),
        'k_0': _num(-2.0, 2.0), 'k_1': _num(-2.0, 2.0), 'k_2': _num(-2.0, 2.0),
        't_P': _num(0.0, 1.0), 'w_P0': _num(0.0, 1.0), 'wake': ('choice', 'miyauchi', 'yasukawa'),
        'tau_P': _num(-5.0, 5.0), 'C_P': _num(-5.0, 5.0), 'C_1': _num(0.0, 10.0),
        'C_2_pos': _num(0.0, 5.0), 'C_2_neg': _num(0.0, 5.0), 'x_P': _num(-1.0, 1.0),
        't_R': _num(0.0, 1.0), 'a_H': _num(0.0, 2.0), 'x_H': _num(-1.0, 1.0),
        'x_R': _num(-1.0, 1.0), 'l_R': _num(-3.0, 3.0), 'k_x': _num(0.0, 2.0),
        'kappa': _num(0.0, 2.0), 'epsilon': _num(0.0, 3.0, True), 'f_alpha': _num(0.0, 10.0, True),
        'gamma_R_pos': _num(0.0, 2.0), 'gamma_R_neg': _num(0.0, 2.0),
        'gamma_R_switch': ('choice', 'x_R', 'l_R')},
    'abkowitz': {},     # the literal / consistent coefficients, as a table (any key: number)
    'actuators': {'rudder_limit_deg': _num(0.0, 90.0, True),
                  'rudder_rate_deg_s': _num(0.0, 1000.0, True),
                  'rudder_time_constant_s': _num(0.0, 100.0, True),
                  'shaft_speed_max_rev_s': _num(0.0, 1000.0, True)},
    'wind': {'model': ('str',), 'frontal_area_m2': _num(0.0, 1e5, True),
             'lateral_area_m2': _num(0.0, 1e6, True), 'lateral_centroid_L': _num(-0.5, 0.5),
             'CD_t': _num(0.0, 5.0), 'CD_lAF_ahead': _num(0.0, 5.0),
             'CD_lAF_astern': _num(0.0, 5.0), 'delta': _num(0.0, 5.0),
             'fujiwara': ('map',)},
    'autopilot': {'nomoto_k': _num(0.0, 100.0, True), 'nomoto_t': _num(0.0, 1e4, True),
                  'k_d': _num(0.0, 1e3, True), 'eta': _num(0.0, 1e3), 'lam': _num(0.0, 10.0, True),
                  'phi': _num(0.0, 1e3, True), 'identified': ('str',)},
    'speeds': {'design_m_s': _num(0.0, 20.0, True), 'run_m_s': ('list',)},
}
REQUIRED = {'': ('name', 'model_variant', 'sources', 'particulars', 'actuators', 'autopilot',
                 'speeds'),
            'particulars': ('lpp_m', 'full_scale_lpp_m', 'scale'),
            'actuators': ('rudder_limit_deg', 'rudder_rate_deg_s')}
MMG_REQUIRED = ('hull_form', 'm_x', 'm_y', 'Y_v', 'Y_r', 'N_v', 'N_r', 'X_vr', 'k_0', 'k_1', 'k_2',
                't_P', 'w_P0', 'wake', 'x_P', 't_R', 'a_H', 'x_H', 'x_R', 'l_R', 'epsilon',
                'gamma_R_pos', 'gamma_R_neg', 'gamma_R_switch')
#: The autopilot gains a ship file sets (heading_autopilot parameters of the same names).
AUTOPILOT_KEYS = ('nomoto_k', 'nomoto_t', 'k_d', 'eta', 'lam', 'phi')


@dataclass(frozen=True)
class ShipFile:
    """A checked ship file (its sections as read, with the file's path)."""

    name: str
    path: str
    model_variant: str
    doc: Mapping[str, Any]

    @property
    def particulars(self) -> Mapping[str, Any]:
        """The ``particulars`` section."""
        return self.doc['particulars']

    @property
    def lpp_m(self) -> float:
        """Length of the plant, full_scale_lpp_m / scale [m]."""
        p = self.particulars
        return p['full_scale_lpp_m'] / p['scale']


def ship_dirs() -> list[str]:
    """Folders searched for ``<name>.yaml``: $VF_SHIP_PATH, the source tree, the install."""
    dirs = [d for d in os.environ.get('VF_SHIP_PATH', '').split(os.pathsep) if d]
    return dirs + config_dirs('ships')


def ship_names() -> list[str]:
    """Return the names of the ship files in :func:`ship_dirs`."""
    out: set[str] = set()
    for d in ship_dirs():
        out |= {f[:-5] for f in os.listdir(d) if f.endswith('.yaml')}
    return sorted(out)


def resolve_ship(name_or_path: str) -> str:
    """Return the path of a ship given as a file path or as a name in :func:`ship_dirs`."""
    if os.path.isfile(name_or_path):
        return os.path.abspath(name_or_path)
    name = name_or_path[:-5] if name_or_path.endswith('.yaml') else name_or_path
    for d in ship_dirs():
        cand = os.path.join(d, name + '.yaml')
        if os.path.isfile(cand):
            return cand
    raise ShipFileError('ship %r not found (looked in: %s)%s'
                        % (name_or_path, ', '.join(ship_dirs()) or 'nowhere',
                           _hint(name, ship_names())))


def _hint(name: str, candidates: Any) -> str:
    close = difflib.get_close_matches(str(name), sorted(candidates), n=1)
    return ' (did you mean %s?)' % close[0] if close else ''


def _check_value(path: str, where: str, kind: tuple, value: Any) -> None:
    if kind[0] == 'num':
        _, low, high, low_open = kind
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ShipFileError('ship %s: %s must be a number, not %r' % (path, where, value))
        if not math.isfinite(value) or value < low or value > high or (low_open and value == low):
            raise ShipFileError('ship %s: %s = %r is out of range %s%g, %g]'
                                % (path, where, value, '(' if low_open else '[', low, high))
    elif kind[0] == 'choice' and value not in kind[1:]:
        raise ShipFileError('ship %s: %s = %r is not one of %s'
                            % (path, where, value, ', '.join(kind[1:])))
    elif kind[0] == 'str' and not isinstance(value, str):
        raise ShipFileError('ship %s: %s must be text, not %r' % (path, where, value))
    elif kind[0] in ('map', 'section') and not isinstance(value, dict):
        raise ShipFileError('ship %s: %s must be a mapping' % (path, where))
    elif kind[0] == 'list' and not isinstance(value, list):
        raise ShipFileError('ship %s: %s must be a list' % (path, where))


def check_ship(doc: Any, path: str) -> None:
    """Refuse an unknown section or key, a missing required one, a value out of range."""
    if not isinstance(doc, dict):
        raise ShipFileError('ship %s: top level must be a mapping' % path)
    for section, keys in [('', doc)] + [(s, doc[s]) for s in SCHEMA if s and s in doc]:
        schema = SCHEMA[section]
        prefix = section + '.' if section else ''
        if section:
            _check_value(path, section, ('section',), keys)
        for key, value in keys.items():
            if section == 'abkowitz':
                _check_value(path, prefix + str(key), _num(-INF, INF), value)
                continue
            if key not in schema:
                raise ShipFileError('ship %s: %s%s is not a ship-file key%s'
                                    % (path, prefix, key, _hint(key, schema)))
            _check_value(path, prefix + key, schema[key], value)
        for key in REQUIRED.get(section, ()):
            if key not in keys:
                raise ShipFileError('ship %s: %s%s is missing' % (path, prefix, key))
    if doc['model_variant'] == 'mmg':
        mmg = doc.get('mmg')
        if mmg is None:
            raise ShipFileError('ship %s: model_variant mmg needs an mmg section' % path)
        for key in MMG_REQUIRED:
            if key not in mmg:
                raise ShipFileError('ship %s: mmg.%s is missing' % (path, key))
        _one_of(path, mmg, 'mmg', ('I_zG_plus_J_z',), ('k_zz_L', 'J_z'))
        _one_of(path, mmg, 'mmg', ('k_x',), ('kappa',))
        _one_of(path, doc['particulars'], 'particulars', ('mass_prime',), ('displacement_m3',))
        _one_of(path, doc['particulars'], 'particulars', ('x_g_L',), ('x_g_m',))
        form = {'crossflow': ('X_0F', 'X_0A', 'C_D', 'C_rY', 'C_rN'),
                'polynomial': ('R_0', 'X_vv', 'X_rr', 'X_vvvv', 'Y_vvv', 'Y_vvr', 'Y_vrr',
                               'Y_rrr', 'N_vvv', 'N_vvr', 'N_vrr', 'N_rrr')}[mmg['hull_form']]
        wake = {'miyauchi': ('tau_P', 'C_P'),
                'yasukawa': ('C_1', 'C_2_pos', 'C_2_neg')}[mmg['wake']]
        for key in form + wake:
            if key not in mmg:
                raise ShipFileError('ship %s: mmg.%s is missing (hull_form %s, wake %s)'
                                    % (path, key, mmg['hull_form'], mmg['wake']))
        for key in ('breadth_m', 'draft_m', 'propeller_diameter_m', 'rudder_area_m2'):
            if key not in doc['particulars']:
                raise ShipFileError('ship %s: particulars.%s is missing' % (path, key))
        _one_of(path, doc['particulars'], 'particulars', ('rudder_aspect_ratio',),
                ('rudder_height_m',))
    for key in AUTOPILOT_KEYS:
        if key not in doc['autopilot']:
            raise ShipFileError('ship %s: autopilot.%s is missing' % (path, key))
    for v in doc['speeds'].get('run_m_s', []):
        _check_value(path, 'speeds.run_m_s', _num(0.0, 20.0, True), v)


def _one_of(path: str, section: Mapping[str, Any], name: str, *groups: tuple[str, ...]) -> None:
    given = [g for g in groups if all(k in section for k in g)]
    if len(given) != 1:
        raise ShipFileError('ship %s: %s needs exactly one of %s'
                            % (path, name, ' or '.join('+'.join(g) for g in groups)))


@functools.lru_cache(maxsize=32)
def _load(path: str, mtime: float) -> ShipFile:
    del mtime
    try:
        with open(path, encoding='utf-8') as f:
            doc = read_yaml(f)
    except (yaml.YAMLError, UnicodeDecodeError) as exc:
        raise ShipFileError('cannot read ship %s: %s' % (path, ' '.join(str(exc).split())))
    except OSError as exc:
        raise ShipFileError('cannot read ship %s: %s' % (path, exc.strerror)) from None
    check_ship(doc, path)
    return ShipFile(name=doc['name'], path=path, model_variant=doc['model_variant'], doc=doc)


def load_ship(name_or_path: str) -> ShipFile:
    """Load and check a ship file by name (``config/ships/NAME.yaml``) or path."""
    path = resolve_ship(name_or_path)
    return _load(path, os.path.getmtime(path))


def hull_of(ship: ShipFile) -> MmgHull:
    """Return the :class:`MmgHull` of an ``mmg`` ship file (lengths in L of the model)."""
    if ship.model_variant != 'mmg':
        raise ShipFileError('ship %s: model_variant %s has no MMG hull'
                            % (ship.path, ship.model_variant))
    p, m = ship.particulars, ship.doc['mmg']
    L = p['lpp_m']
    d_m = p['draft_m']
    ar_m2 = p['rudder_area_m2']
    if 'rudder_aspect_ratio' in p:
        lam = p['rudder_aspect_ratio']
    else:
        lam = p['rudder_height_m'] ** 2 / ar_m2
    mass = p['mass_prime'] if 'mass_prime' in p else p['displacement_m3'] / (0.5 * L * L * d_m)
    xg = p['x_g_L'] if 'x_g_L' in p else p['x_g_m'] / L
    ij = m['I_zG_plus_J_z'] if 'I_zG_plus_J_z' in m else mass * m['k_zz_L'] ** 2 + m['J_z']
    kappa = m['k_x'] / m['epsilon'] if 'k_x' in m else m['kappa']
    f_alpha = m.get('f_alpha', 6.13 * lam / (2.25 + lam))
    poly = m['hull_form'] == 'polynomial'
    vals = dict(
        name=ship.name, lpp_full=p['full_scale_lpp_m'], b=p['breadth_m'] / L, d=d_m / L,
        mass=mass, xg=xg, dp=p['propeller_diameter_m'] / L, ar=ar_m2 / L ** 2, lambda_r=lam,
        f_alpha=f_alpha, xr=m['x_R'], mx=m['m_x'], my=m['m_y'], ij=ij,
        hull_form=m['hull_form'], x_0f=-m['R_0'] if poly else m['X_0F'], x_vr=m['X_vr'],
        y_v=m['Y_v'], y_r=m['Y_r'], n_v=m['N_v'], n_r=m['N_r'],
        kt=(m['k_0'], m['k_1'], m['k_2']), t_p=m['t_P'], w_p0=m['w_P0'], wake=m['wake'],
        xp=m['x_P'], t_r=m['t_R'], a_h=m['a_H'], xh=m['x_H'], lr=m['l_R'], kappa=kappa,
        eps_r=m['epsilon'], gamma_pos=m['gamma_R_pos'], gamma_neg=m['gamma_R_neg'],
        x_gamma=m[m['gamma_R_switch']])
    if poly:
        vals.update(x_0a=-m['R_0'], c_d=0.0, c_ry=0.0, c_rn=0.0)
        for key in ('X_vv', 'X_rr', 'X_vvvv', 'Y_vvv', 'Y_vvr', 'Y_vrr', 'Y_rrr', 'N_vvv',
                    'N_vvr', 'N_vrr', 'N_rrr'):
            vals[key.lower()] = m[key]
    else:
        vals.update(x_0a=m['X_0A'], c_d=m['C_D'], c_ry=m['C_rY'], c_rn=m['C_rN'])
    if m['wake'] == 'miyauchi':
        vals.update(tau_p=m['tau_P'], c_p=m['C_P'])
    else:
        vals.update(tau_p=0.0, c_p=0.0, c_1=m['C_1'], c_2_pos=m['C_2_pos'], c_2_neg=m['C_2_neg'])
    return MmgHull(**vals)


def scenario_values(ship: ShipFile, reference: str | None = None) -> dict[str, dict[str, Any]]:
    """
    Return the scenario parameters a ship sets: {``ship_sim``: ..., ``heading_autopilot``: ...}.

    :param reference: how the scenario names the ship (default: the file's path)
    """
    p, a = ship.particulars, ship.doc['actuators']
    limit = math.radians(a['rudder_limit_deg'])
    sim: dict[str, Any] = {
        'ship': reference or ship.path, 'model_variant': ship.model_variant,
        'scale': float(p['scale']), 'rudder_limit': limit,
        'rudder_rate_limit': math.radians(a['rudder_rate_deg_s'])}
    if 'rudder_time_constant_s' in a:
        sim['rudder_time_constant'] = float(a['rudder_time_constant_s'])
    if 'shaft_speed_max_rev_s' in a:
        sim['shaft_speed_max'] = float(a['shaft_speed_max_rev_s'])
    pilot = {k: float(ship.doc['autopilot'][k]) for k in AUTOPILOT_KEYS}
    pilot['delta_max'] = limit
    return {'ship_sim': sim, 'heading_autopilot': pilot}
