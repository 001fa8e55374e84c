"""
Figures like the paper's Figs. 5-8 from mission bags (matplotlib, Agg, PNG).

Several bags draw one overlaid figure set, labelled by their scenario titles, as the paper
overlays the straight and the curved path. :func:`draw_comparison` overlays in-process runs of
one scenario (trajectory, cross-track error and rudder), labelled by ``meta['label']``. Axes
follow the paper: North up, East right for the trajectory; angles in degrees, NED (heading
clockwise from North).
"""

import math
import os
from typing import Protocol, Sequence

import matplotlib
import numpy as np

from ship_lab.replay import BagSeries
from ship_common.angles import wrap_to_pi
from ship_mission.suite_config import SuiteConfig
from ship_mission.time_series import TimeSeries
from waypoint_manager.path import make_path

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402  (after the backend is chosen)

COLORS = ('tab:blue', 'tab:red', 'tab:green', 'tab:purple', 'tab:orange')


class Plotted(Protocol):
    """What the figures need of a run: its time series and (if known) its configuration."""

    series: TimeSeries
    config: SuiteConfig | None


def _label(bs: Plotted) -> str:
    """Return the run's short name in a legend: its label, else its scenario (not the title)."""
    meta = bs.series.meta
    return meta.get('label') or meta.get('scenario') or meta.get('title') or 'bag'


def draw_figures(series: Sequence[BagSeries], out_dir: str) -> list[str]:
    """Draw figs. 5-8 for the given bags into ``out_dir``; return the PNG paths."""
    os.makedirs(out_dir, exist_ok=True)
    paths = [
        _fig5(series, out_dir),
        _panels(series, FIG6, 'Fig. 6: heading and surge speed (desired vs true), sway speed',
                out_dir, 'fig6_heading_speed.png'),
        _panels(series, FIG7, 'Fig. 7: course (desired vs true) and crab angle', out_dir,
                'fig7_course_crab.png'),
        _panels(series, FIG8, 'Fig. 8: cross-track error and rudder angle', out_dir,
                'fig8_cte_rudder.png'),
    ]
    plt.close('all')
    return paths


def draw_comparison(runs: Sequence[Plotted], out_dir: str, name: str, title: str) -> list[str]:
    """Overlay runs of one scenario: trajectory and (y_e, rudder); return the PNG paths."""
    os.makedirs(out_dir, exist_ok=True)
    paths = [_fig5(runs, out_dir, 'Trajectory: %s' % title, '%s_trajectory.png' % name),
             _panels(runs, FIG8, 'Cross-track error and rudder: %s' % title, out_dir,
                     '%s_cte_rudder.png' % name)]
    plt.close('all')
    return paths


def draw_seed_spread(kpis: Sequence[dict], panels: Sequence[tuple[str, str]], out_dir: str,
                     name: str, title: str) -> str:
    """
    Draw the spread over the seeds: per KPI a panel, per law one dot a seed, mean and interval.

    :param kpis: one dict per run with ``law`` and the KPIs (None: the run has none)
    :param panels: (KPI key, panel title) in order
    :returns: the PNG path (``<name>_seeds.png``)
    """
    from ship_lab.seed_stats import interval
    os.makedirs(out_dir, exist_ok=True)
    laws = list(dict.fromkeys(k['law'] for k in kpis))
    cols = min(3, len(panels))
    nrows = math.ceil(len(panels) / cols)
    fig, axes = plt.subplots(nrows, cols, figsize=(4.2 * cols, 3.4 * nrows + 0.6),
                             squeeze=False)
    for ax in axes.flat[len(panels):]:
        ax.set_visible(False)
    rng = np.random.default_rng(0)   # horizontal jitter only, the values are as measured
    for ax, (key, label) in zip(axes.flat, panels):
        for i, law in enumerate(laws):
            vals = [k.get(key) for k in kpis if k['law'] == law]
            v = np.array([x for x in vals if x is not None and math.isfinite(x)], float)
            c = COLORS[i % len(COLORS)]
            ax.scatter(i + rng.uniform(-0.12, 0.12, len(v)), v, s=14, alpha=0.6, color=c)
            iv = interval(list(v))
            if iv.mean is not None:
                lo = iv.mean if iv.lo is None else iv.lo
                hi = iv.mean if iv.hi is None else iv.hi
                ax.errorbar([i + 0.3], [iv.mean], yerr=[[iv.mean - lo], [hi - iv.mean]],
                            fmt='o', color='k', ms=4, capsize=4)
            if len(v) < len(vals):
                ax.annotate('%d n/a' % (len(vals) - len(v)), (i, 0.02),
                            xycoords=('data', 'axes fraction'), fontsize=7, ha='center')
        if not any(k.get(key) is not None for k in kpis):
            ax.text(0.5, 0.5, 'no run has this KPI', transform=ax.transAxes, ha='center',
                    va='center', fontsize=9, color='0.4')
            ax.set_yticks([])
        ax.set_xticks(range(len(laws)), laws, rotation=20, fontsize=8)
        ax.set_xlim(-0.6, len(laws) - 0.4)
        ax.set_title(label, fontsize=9)
        ax.grid(True, alpha=0.3)
    fig.suptitle('%s: one dot a seed; black: mean and 95 %% interval' % title, fontsize=10)
    return _save(fig, out_dir, '%s_seeds.png' % name)


def _fig5(series: Sequence[Plotted], out_dir: str,
          title: str = 'Fig. 5: path following with the time-varying vector field',
          name: str = 'fig5_trajectory.png') -> str:
    fig, ax = plt.subplots(figsize=(7.0, 8.0))
    drawn_wps = False
    drawn_paths = set()
    for i, bs in enumerate(series):
        c = COLORS[i % len(COLORS)]
        d = bs.series.data
        if bs.config is not None and bs.config.waypoints not in drawn_paths:
            drawn_paths.add(bs.config.waypoints)
            pts = make_path(bs.config.waypoints).sample(0.5)
            ax.plot(pts[:, 1], pts[:, 0], '--', color=c, lw=1.0, alpha=0.8,
                    label='path: %s' % bs.config.waypoints.path_type)
            if not drawn_wps:
                wps = bs.config.waypoints.waypoints()
                ax.plot(wps[:, 1], wps[:, 0], 'ks', ms=6, label='waypoints')
                for k, (n, e) in enumerate(wps):
                    ax.annotate('wpt%d' % (k + 1), (e, n), textcoords='offset points',
                                xytext=(6, -3), fontsize=8)
                drawn_wps = True
        ax.plot(d['y'], d['x'], '-', color=c, lw=1.6, label='ship: %s' % _label(bs))
    if series and series[0].config is not None:
        ship = series[0].config.ship
        if ship.current_speed > 0.0:
            b = math.radians(ship.current_direction_deg)
            x0, y0 = 60.0, -20.0
            scale = 60.0   # arrow length [m] on the chart
            ax.annotate('', xy=(y0 + scale * math.sin(b), x0 + scale * math.cos(b)),
                        xytext=(y0, x0), arrowprops={'arrowstyle': '->', 'lw': 2.0,
                                                     'color': 'tab:cyan'})
            # The label at the arrow's tail, on the side away from the arrow.
            ax.annotate('current %.2f m/s\ntoward %.0f deg'
                        % (ship.current_speed, ship.current_direction_deg), (y0, x0),
                        textcoords='offset points',
                        xytext=(-10.0 * math.sin(b), -10.0 * math.cos(b)), fontsize=8,
                        color='tab:cyan', ha='center' if abs(math.sin(b)) < 0.5
                        else ('right' if math.sin(b) > 0 else 'left'),
                        va='top' if math.cos(b) > -0.5 else 'bottom')
    ax.set_xlabel('East y [m]')
    ax.set_ylabel('North x [m]')
    ax.set_aspect('equal', adjustable='datalim')
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc='upper left')
    ax.set_title(title)
    return _save(fig, out_dir, name)


def _course(d: dict) -> np.ndarray:
    a = d['psi'] + d['beta']
    return np.degrees(wrap_to_pi(a))


#: One panel: (y label, [(values of a series' data, line style, label template)]); '%s' in a
#: template is the bag's label.
FIG6 = [
    ('heading psi [deg]', [(lambda d: np.degrees(d['psi_d']), '--', 'desired, %s'),
                           (lambda d: np.degrees(d['psi']), '-', 'true, %s')]),
    ('surge u [m/s]', [(None, '--', 'desired, %s'),
                       (lambda d: d['u_r'], '-', 'true (through water), %s')]),
    ('sway v [m/s]\n(over ground)', [(lambda d: d['v'], '-', '%s')]),
]
FIG7 = [
    ('course chi [deg]', [(lambda d: np.degrees(d['chi_d']), '--', 'desired, %s'),
                          (_course, '-', 'true, %s')]),
    ('crab angle beta [deg]', [(lambda d: np.degrees(d['beta']), '-', '%s')]),
]
FIG8 = [
    ('cross-track error y_e [m]\n(+ starboard of path)', [(lambda d: d['y_e'], '-', '%s')]),
    ('rudder delta [deg]\n(+ to starboard)', [(lambda d: np.degrees(d['delta']), '-', '%s')]),
]


def _panels(series: Sequence[Plotted], panels: list, title: str, out_dir: str,
            name: str) -> str:
    """Draw time-series panels, one line per series and entry; ``None`` is the desired speed."""
    fig, axes = plt.subplots(len(panels), 1, figsize=(9.0, 2.7 * len(panels) + 0.6),
                             sharex=True)
    for i, bs in enumerate(series):
        c = COLORS[i % len(COLORS)]
        d = bs.series.data
        lab = _label(bs)
        for ax, (_, lines) in zip(axes, panels):
            for values, style, template in lines:
                lw = 1.0 if style == '--' else 1.4
                if values is None:
                    if bs.config is not None:
                        ax.axhline(bs.config.ship.desired_speed, color=c, ls=style, lw=lw,
                                   label=template % lab)
                    continue
                ax.plot(d['t'], values(d), style, color=c, lw=lw, label=template % lab)
    for ax, (ylabel, _) in zip(axes, panels):
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc='best')
    axes[-1].set_xlabel('time [s]')
    axes[0].set_title(title)
    return _save(fig, out_dir, name)


def _save(fig: 'plt.Figure', out_dir: str, name: str) -> str:
    path = os.path.join(out_dir, name)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
