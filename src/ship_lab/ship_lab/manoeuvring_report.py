"""
manoeuvring_report: the IMO standard manoeuvres of a ship at a speed, with a verdict each.

The manoeuvres and criteria of IMO resolution MSC.137(76), Standards for ship manoeuvrability
(docs/manoeuvring_report.md), run on the plant of a ship file (ship_sim.ship_file) from a
steady approach at the given speed with the propeller's shaft speed held constant (the one that
holds the speed straight ahead) and the rudder moved at the ship's normal rudder rate:

* turning circle to starboard and to port with 35 deg rudder: advance (at 90 deg heading
  change) and tactical diameter (at 180 deg), in L; criteria advance <= 4.5 L, tactical
  diameter <= 5 L;
* initial turning: 10 deg rudder, the track reach when the heading has changed 10 deg
  <= 2.5 L;
* 10/10 and 20/20 zig-zags to starboard first: overshoots, time to the first rudder reversal,
  the period; criteria on the 10/10 first overshoot (10 deg if L/V < 10 s, 20 deg if
  L/V >= 30 s, 5 + L/(2V) deg between) and second overshoot (25, 40, 17.5 + 0.75 L/V deg)
  and the 20/20 first overshoot (25 deg), L/V at full scale (Froude);
* stopping (full astern, track reach <= 15 L, 20 L for large ships): not computed, the plants
  model no astern thrust (docs/mmg_plant.md).

Writes ``report.json``, ``report.html`` and the figures into ``--out``; ``--json FILE`` writes
the JSON elsewhere too. Pure apart from the files written.
"""

import argparse
import html
import json
import math
import os
import sys
from typing import Any, Callable

import numpy as np

from ship_common import cli
from ship_sim.esso_osaka import ShipParams, ShipState
from ship_sim.plants import make_plant
from ship_sim.ship_file import load_ship, scenario_values, ShipFile, ShipFileError

#: Control period of the manoeuvres [s] (the suite's); the plant integrates at its own step.
DT = 0.1


def ship_params(ship: ShipFile, speed: float, name: str | None = None) -> ShipParams:
    """Return the plant parameters of ``ship`` at ``speed`` [m/s]: no current, no wind."""
    vals = scenario_values(ship, reference=name)['ship_sim']
    return ShipParams(**vals, u0=speed, desired_speed=speed, psi0_deg=0.0)


class Record:
    """A manoeuvre's samples: t [s], x, y [m], heading change [rad, unwrapped], rudder, u, n."""

    def __init__(self) -> None:
        """Start empty."""
        self.t: list[float] = []
        self.x: list[float] = []
        self.y: list[float] = []
        self.psi: list[float] = []
        self.delta: list[float] = []
        self.u: list[float] = []

    def add(self, t: float, s: ShipState, psi: float) -> None:
        """Add one sample."""
        self.t.append(t)
        self.x.append(s.x)
        self.y.append(s.y)
        self.psi.append(psi)
        self.delta.append(s.delta)
        self.u.append(s.u_r)

    def arrays(self) -> dict[str, np.ndarray]:
        """Return the samples as arrays."""
        return {k: np.asarray(getattr(self, k)) for k in ('t', 'x', 'y', 'psi', 'delta', 'u')}


def run(p: ShipParams, command: Callable[[float, float], float], stop: Callable[[float], bool],
        t_max: float) -> dict[str, np.ndarray]:
    """
    Run one manoeuvre from the steady approach: rudder ``command(t, heading change)`` [rad].

    The shaft speed is held at the one that keeps ``desired_speed`` straight ahead; the run
    ends when ``stop(heading change)`` or at ``t_max`` [s].
    """
    plant = make_plant(p, p.u0)
    n = plant.shaft_speed_for(p.desired_speed)
    s = ShipState(p.u0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    rec = Record()
    psi, t = 0.0, 0.0
    rec.add(t, s, psi)
    for _ in range(int(round(t_max / DT))):
        cmd = command(t, psi)
        prev = s.psi
        s = plant.step(s, cmd, n, DT)
        psi += math.remainder(s.psi - prev, 2.0 * math.pi)
        t += DT
        rec.add(t, s, psi)
        if stop(psi):
            break
    out = rec.arrays()
    out['n'] = np.array(n)
    return out


def crossing(a: np.ndarray, level: float, *cols: np.ndarray) -> tuple[float, ...] | None:
    """Return the columns linearly interpolated where ``a`` first reaches ``level`` (or None)."""
    idx = np.nonzero(a >= level)[0]
    if not len(idx) or idx[0] == 0:
        return None
    k = idx[0]
    w = (level - a[k - 1]) / (a[k] - a[k - 1])
    return tuple(float(c[k - 1] + w * (c[k] - c[k - 1])) for c in cols)


def turning(p: ShipParams, L: float, side: int, rudder_deg: float = 35.0) -> dict[str, Any]:
    """Run a turning circle with ``rudder_deg`` to ``side`` (+1 starboard, -1 port); in L."""
    d = side * math.radians(rudder_deg)
    r = run(p, lambda t, psi: d, lambda psi: side * psi >= math.radians(360.0), 200.0 * L / p.u0)
    turn = side * r['psi']
    track = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(r['x']), np.diff(r['y'])))])
    at90 = crossing(turn, math.radians(90.0), r['x'], r['y'], r['t'])
    at180 = crossing(turn, math.radians(180.0), r['x'], r['y'], r['t'])
    steady = r['t'] >= r['t'][-1] - 0.25 * (r['t'][-1] - (at180[2] if at180 else 0.0))
    out: dict[str, Any] = {
        'rudder_deg': side * rudder_deg,
        'advance_L': at90[0] / L if at90 else None,
        'transfer_L': side * at90[1] / L if at90 else None,
        'tactical_diameter_L': side * at180[1] / L if at180 else None,
        'time_to_90_s': at90[2] if at90 else None,
        'time_to_180_s': at180[2] if at180 else None,
        'track_reach_to_90_L': float(np.interp(at90[2], r['t'], track)) / L if at90 else None,
        'steady_speed_ratio': float(np.mean(r['u'][steady]) / p.u0),
        'steady_rate_deg_s': float(np.degrees(np.mean(np.gradient(turn, DT)[steady]))),
        'shaft_speed_rev_s': float(r['n'])}
    out['_series'] = r
    return out


def initial_turning(p: ShipParams, L: float, side: int = 1) -> dict[str, Any]:
    """10 deg rudder: the track reach when the heading has changed 10 deg, in L."""
    d = side * math.radians(10.0)
    r = run(p, lambda t, psi: d, lambda psi: side * psi >= math.radians(10.0), 100.0 * L / p.u0)
    track = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(r['x']), np.diff(r['y'])))])
    hit = crossing(side * r['psi'], math.radians(10.0), track, r['x'], r['t'])
    return {'rudder_deg': side * 10.0,
            'track_reach_L': hit[0] / L if hit else None,
            'advance_L': hit[1] / L if hit else None,
            'time_s': hit[2] if hit else None}


def zigzag(p: ShipParams, L: float, amplitude_deg: float, side: int = 1) -> dict[str, Any]:
    """
    A/A zig-zag, ``side`` first: rudder to +-A, reversed when the heading change reaches +-A.

    The first overshoot is the heading change beyond A after the first reversal (to the peak
    before the second), the second the one beyond -A after the second reversal; both in deg
    and counted on the same definition. Times: the first reversal (rudder order at t = 0) and
    the period, first to third reversal.
    """
    a = math.radians(amplitude_deg)
    state = {'cmd': side * a, 'reversals': []}

    def command(t: float, psi: float) -> float:
        dev = side * psi
        flips = state['reversals']
        if len(flips) % 2 == 0 and dev >= a:
            flips.append(t)
            state['cmd'] = -side * a
        elif len(flips) % 2 == 1 and dev <= -a:
            flips.append(t)
            state['cmd'] = side * a
        return state['cmd']

    r = run(p, command, lambda psi: len(state['reversals']) >= 4, 200.0 * L / p.u0)
    flips = state['reversals']
    dev = np.degrees(side * r['psi'])
    t = r['t']
    out: dict[str, Any] = {'amplitude_deg': amplitude_deg, 'first_side': 'starboard'
                           if side > 0 else 'port',
                           'first_overshoot_deg': None, 'second_overshoot_deg': None,
                           'time_to_first_reversal_s': flips[0] if flips else None,
                           'period_s': flips[2] - flips[0] if len(flips) >= 3 else None}
    if len(flips) >= 2:
        w = (t >= flips[0]) & (t <= flips[1])
        out['first_overshoot_deg'] = float(dev[w].max() - amplitude_deg)
    if len(flips) >= 3:
        w = (t >= flips[1]) & (t <= flips[2])
        out['second_overshoot_deg'] = float(-dev[w].min() - amplitude_deg)
    out['reversals_s'] = list(flips)
    out['_series'] = r
    return out


def overshoot_limits(l_over_v: float) -> tuple[float, float]:
    """MSC.137(76) 5.3.3: the 10/10 first and second overshoot limits [deg] at L/V [s]."""
    if l_over_v < 10.0:
        return 10.0, 25.0
    if l_over_v >= 30.0:
        return 20.0, 40.0
    return 5.0 + 0.5 * l_over_v, 17.5 + 0.75 * l_over_v


def criteria(rep: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """Return each MSC.137(76) criterion: value, limit, pass (None: not computed)."""
    first, second = overshoot_limits(rep['l_over_v_full_scale_s'])

    def c(value: float | None, limit: float, what: str) -> dict[str, Any]:
        return {'value': value, 'limit': limit, 'what': what,
                'pass': None if value is None else bool(value <= limit)}
    adv = [rep[k]['advance_L'] for k in ('turning_35_starboard', 'turning_35_port')]
    td = [rep[k]['tactical_diameter_L'] for k in ('turning_35_starboard', 'turning_35_port')]
    it = [rep[k]['track_reach_L'] for k in ('initial_turning_starboard', 'initial_turning_port')]

    def worst(v: list[float | None]) -> float | None:
        return None if any(x is None for x in v) else max(v)
    out = {
        'advance': c(worst(adv), 4.5, 'advance, 35 deg turning circle (worse side) [L]'),
        'tactical_diameter': c(worst(td), 5.0, 'tactical diameter, 35 deg (worse side) [L]'),
        'initial_turning': c(worst(it), 2.5, 'track reach to 10 deg heading change, 10 deg '
                             'rudder (worse side) [L]'),
        'zigzag_10_first_overshoot': c(rep['zigzag_10_starboard']['first_overshoot_deg'],
                                       first, '10/10 first overshoot [deg]'),
        'zigzag_10_second_overshoot': c(rep['zigzag_10_starboard']['second_overshoot_deg'],
                                        second, '10/10 second overshoot [deg]'),
        'zigzag_20_first_overshoot': c(rep['zigzag_20_starboard']['first_overshoot_deg'],
                                       25.0, '20/20 first overshoot [deg]'),
        'stopping': {'value': None, 'limit': 15.0, 'pass': None,
                     'what': 'full astern track reach [L] (20 L for large ships): not computed, '
                     'the plant models no astern thrust'},
    }
    return out


def report(ship: ShipFile, speed: float, name: str | None = None) -> dict[str, Any]:
    """Run every manoeuvre of ``ship`` at ``speed`` [m/s]; return the results, with series."""
    p = ship_params(ship, speed, name)
    L = make_plant(p, p.u0).L
    scale = p.scale
    rep: dict[str, Any] = {
        'ship': {'name': ship.name, 'path': ship.path, 'model_variant': ship.model_variant,
                 'lpp_m': L, 'scale': scale, 'full_scale_lpp_m': L * scale,
                 'rudder_rate_deg_s': math.degrees(p.rudder_rate_limit)},
        'speed_m_s': speed,
        'froude_number': speed / math.sqrt(9.81 * L),
        'l_over_v_s': L / speed,
        'l_over_v_full_scale_s': L / speed * math.sqrt(scale),
        'approach': 'steady straight run at speed_m_s, shaft speed held constant',
    }
    rep['turning_35_starboard'] = turning(p, L, 1)
    rep['turning_35_port'] = turning(p, L, -1)
    rep['initial_turning_starboard'] = initial_turning(p, L, 1)
    rep['initial_turning_port'] = initial_turning(p, L, -1)
    rep['zigzag_10_starboard'] = zigzag(p, L, 10.0, 1)
    rep['zigzag_10_port'] = zigzag(p, L, 10.0, -1)
    rep['zigzag_20_starboard'] = zigzag(p, L, 20.0, 1)
    rep['imo'] = criteria(rep)
    return rep


def jsonable(rep: dict[str, Any]) -> dict[str, Any]:
    """Return the report without its series (what ``report.json`` holds)."""
    return {k: ({kk: vv for kk, vv in v.items() if kk != '_series'} if isinstance(v, dict)
                else v) for k, v in rep.items()}


def figures(rep: dict[str, Any], out: str) -> list[str]:
    """Draw the turning circles and the zig-zags; return the files written."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    L = rep['ship']['lpp_m']
    paths = []
    fig, ax = plt.subplots(figsize=(6, 6))
    for key in ('turning_35_starboard', 'turning_35_port'):
        s = rep[key]['_series']
        ax.plot(s['y'] / L, s['x'] / L, label=key.replace('_', ' '))
    ax.set_xlabel('transfer y / L (starboard +)')
    ax.set_ylabel('advance x / L')
    ax.set_aspect('equal')
    ax.grid(True)
    ax.legend()
    paths.append(os.path.join(out, 'turning.png'))
    fig.savefig(paths[-1], dpi=100)
    plt.close(fig)
    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=False)
    for ax, key in zip(axes, ('zigzag_10_starboard', 'zigzag_20_starboard')):
        s = rep[key]['_series']
        ax.plot(s['t'], np.degrees(s['psi']), label='heading change [deg]')
        ax.plot(s['t'], np.degrees(s['delta']), label='rudder [deg]')
        ax.set_title(key.replace('_', ' '))
        ax.grid(True)
        ax.legend(loc='upper right')
    axes[-1].set_xlabel('t [s]')
    fig.tight_layout()
    paths.append(os.path.join(out, 'zigzag.png'))
    fig.savefig(paths[-1], dpi=100)
    plt.close(fig)
    return paths


def _fmt(v: Any) -> str:
    if v is None:
        return 'not computed'
    if isinstance(v, bool):
        return 'pass' if v else 'FAIL'
    if isinstance(v, float):
        return '%.3g' % v
    return str(v)


def write_html(rep: dict[str, Any], path: str, images: list[str]) -> None:
    """Write a self-contained-enough ``report.html`` (the criteria table and the figures)."""
    s = rep['ship']
    rows = ''.join('<tr><td>%s</td><td>%s</td><td>%s</td><td>%s</td></tr>'
                   % (html.escape(c['what']), _fmt(c['value']), _fmt(c['limit']),
                      'not computed' if c['pass'] is None else _fmt(c['pass']))
                   for c in rep['imo'].values())
    man = ''
    for key in ('turning_35_starboard', 'turning_35_port', 'initial_turning_starboard',
                'initial_turning_port', 'zigzag_10_starboard', 'zigzag_10_port',
                'zigzag_20_starboard'):
        vals = ', '.join('%s %s' % (k, _fmt(v)) for k, v in rep[key].items()
                         if not k.startswith('_') and not isinstance(v, list))
        man += '<li><b>%s</b>: %s</li>' % (key.replace('_', ' '), html.escape(vals))
    imgs = ''.join('<p><img src="%s" alt="%s"></p>' % (os.path.basename(i), os.path.basename(i))
                   for i in images)
    body = ('<!DOCTYPE html><html><head><meta charset="utf-8"><title>Manoeuvring report: %s'
            '</title></head><body><h1>Manoeuvring report: %s</h1><p>%s plant, L = %.4g m '
            '(1:%g of %.4g m), speed %.4g m/s (Fn %.3f), L/V %.3g s (full scale %.3g s); '
            'steady approach, shaft speed held, rudder rate %.4g deg/s. Criteria of IMO '
            'MSC.137(76).</p><table border="1" cellpadding="4"><tr><th>criterion</th>'
            '<th>value</th><th>limit</th><th>verdict</th></tr>%s</table><h2>Manoeuvres</h2>'
            '<ul>%s</ul>%s</body></html>\n'
            % (html.escape(s['name']), html.escape(s['name']), s['model_variant'], s['lpp_m'],
               s['scale'], s['full_scale_lpp_m'], rep['speed_m_s'], rep['froude_number'],
               rep['l_over_v_s'], rep['l_over_v_full_scale_s'], s['rudder_rate_deg_s'], rows,
               man, imgs))
    with open(path, 'w', encoding='utf-8') as f:
        f.write(body)


def build_parser() -> argparse.ArgumentParser:
    """Return the command-line parser of ``manoeuvring_report``."""
    ap = argparse.ArgumentParser(prog='manoeuvring_report', description=__doc__.splitlines()[1])
    cli.add_ship(ap, 'the manoeuvres', default='esso_osaka_mmg')
    ap.add_argument('--speed', type=float, default=None, metavar='M_S',
                    help="approach speed [m/s] at the plant's scale (default: the ship file's "
                    'design speed)')
    cli.add_out(ap, 'report.json, report.html and the figures',
                default_text='out/manoeuvring-<ship>')
    cli.add_json(ap, 'the report')
    return ap


def main(argv: list[str] | None = None) -> int:
    """Command line of ``manoeuvring_report``."""
    args = build_parser().parse_args(argv)
    try:
        ship = load_ship(args.ship)
    except ShipFileError as exc:
        print('manoeuvring_report: %s' % exc, file=sys.stderr)
        return 2
    speed = ship.doc['speeds']['design_m_s'] if args.speed is None else args.speed
    if not (math.isfinite(speed) and 0.0 < speed <= 20.0):
        print('manoeuvring_report: --speed must be in (0, 20] m/s', file=sys.stderr)
        return 2
    rep = report(ship, speed, args.ship)
    out = args.out or os.path.join('out', 'manoeuvring-%s' % ship.name)
    js = jsonable(rep)
    try:
        os.makedirs(out, exist_ok=True)
        images = figures(rep, out)
        write_html(rep, os.path.join(out, 'report.html'), images)
        for path in [os.path.join(out, 'report.json')] + ([args.json] if args.json else []):
            with open(path, 'w', encoding='utf-8') as f:
                json.dump(js, f, indent=2)
            print('written: %s' % path)
        print('written: %s' % os.path.join(out, 'report.html'))
    except OSError as exc:
        print('manoeuvring_report: cannot write output: %s' % exc, file=sys.stderr)
        return 1
    for key, c in js['imo'].items():
        print('%-28s %-12s limit %-6s %s' % (key, _fmt(c['value']), _fmt(c['limit']),
                                             'not computed' if c['pass'] is None
                                             else _fmt(c['pass'])))
    return 0


if __name__ == '__main__':
    sys.exit(main())
