"""
Figures like the paper's Figs. 5-8 from mission bags (matplotlib, Agg, PNG).

Several bags draw one overlaid figure set, labelled by their scenario titles, as the paper
overlays the straight and the curved path. Axes follow the paper: North up, East right for the
trajectory; angles in degrees, NED (heading clockwise from North).
"""

import math
import os
from typing import Sequence

import matplotlib
import numpy as np

from mission_tools.bag_series import BagSeries
from waypoint_manager.path import make_path

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402  (after the backend is chosen)

COLORS = ('tab:blue', 'tab:red', 'tab:green', 'tab:purple', 'tab:orange')


def _label(bs: BagSeries) -> str:
    meta = bs.series.meta
    return meta.get('title') or meta.get('scenario') or 'bag'


def draw_figures(series: Sequence[BagSeries], out_dir: str) -> list[str]:
    """Draw figs. 5-8 for the given bags into ``out_dir``; return the PNG paths."""
    os.makedirs(out_dir, exist_ok=True)
    paths = [_fig5(series, out_dir), _fig6(series, out_dir), _fig7(series, out_dir),
             _fig8(series, out_dir)]
    plt.close('all')
    return paths


def _fig5(series: Sequence[BagSeries], out_dir: str) -> str:
    fig, ax = plt.subplots(figsize=(7.0, 8.0))
    drawn_wps = False
    for i, bs in enumerate(series):
        c = COLORS[i % len(COLORS)]
        d = bs.series.data
        if bs.config is not None:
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
            ax.text(y0 + 2.0, x0 - 12.0, 'current %.2f m/s\ntoward %.0f deg'
                    % (ship.current_speed, ship.current_direction_deg), fontsize=8,
                    color='tab:cyan')
    ax.set_xlabel('East y [m]')
    ax.set_ylabel('North x [m]')
    ax.set_aspect('equal', adjustable='datalim')
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc='upper left')
    ax.set_title('Fig. 5: path following with the time-varying vector field')
    return _save(fig, out_dir, 'fig5_trajectory.png')


def _fig6(series: Sequence[BagSeries], out_dir: str) -> str:
    fig, axes = plt.subplots(3, 1, figsize=(9.0, 8.0), sharex=True)
    for i, bs in enumerate(series):
        c = COLORS[i % len(COLORS)]
        d = bs.series.data
        lab = _label(bs)
        axes[0].plot(d['t'], np.degrees(d['psi_d']), '--', color=c, lw=1.0,
                     label='desired, %s' % lab)
        axes[0].plot(d['t'], np.degrees(d['psi']), '-', color=c, lw=1.4, label='true, %s' % lab)
        if bs.config is not None:
            axes[1].axhline(bs.config.ship.desired_speed, color=c, ls='--', lw=1.0,
                            label='desired, %s' % lab)
        axes[1].plot(d['t'], d['u_r'], '-', color=c, lw=1.4, label='true (through water), %s'
                     % lab)
        axes[2].plot(d['t'], d['v'], '-', color=c, lw=1.2, label=lab)
    axes[0].set_ylabel('heading psi [deg]')
    axes[1].set_ylabel('surge u [m/s]')
    axes[2].set_ylabel('sway v [m/s]\n(over ground)')
    axes[2].set_xlabel('time [s]')
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc='best')
    axes[0].set_title('Fig. 6: heading and surge speed (desired vs true), sway speed')
    return _save(fig, out_dir, 'fig6_heading_speed.png')


def _fig7(series: Sequence[BagSeries], out_dir: str) -> str:
    fig, axes = plt.subplots(2, 1, figsize=(9.0, 6.5), sharex=True)
    for i, bs in enumerate(series):
        c = COLORS[i % len(COLORS)]
        d = bs.series.data
        lab = _label(bs)
        chi = np.degrees(np.arctan2(np.sin(d['psi'] + d['beta']), np.cos(d['psi'] + d['beta'])))
        axes[0].plot(d['t'], np.degrees(d['chi_d']), '--', color=c, lw=1.0,
                     label='desired, %s' % lab)
        axes[0].plot(d['t'], chi, '-', color=c, lw=1.4, label='true, %s' % lab)
        axes[1].plot(d['t'], np.degrees(d['beta']), '-', color=c, lw=1.2, label=lab)
    axes[0].set_ylabel('course chi [deg]')
    axes[1].set_ylabel('crab angle beta [deg]')
    axes[1].set_xlabel('time [s]')
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc='best')
    axes[0].set_title('Fig. 7: course (desired vs true) and crab angle')
    return _save(fig, out_dir, 'fig7_course_crab.png')


def _fig8(series: Sequence[BagSeries], out_dir: str) -> str:
    fig, axes = plt.subplots(2, 1, figsize=(9.0, 6.5), sharex=True)
    for i, bs in enumerate(series):
        c = COLORS[i % len(COLORS)]
        d = bs.series.data
        lab = _label(bs)
        axes[0].plot(d['t'], d['y_e'], '-', color=c, lw=1.3, label=lab)
        axes[1].plot(d['t'], np.degrees(d['delta']), '-', color=c, lw=1.1, label=lab)
    axes[0].axhline(0.0, color='k', lw=0.6)
    axes[0].set_ylabel('cross-track error y_e [m]\n(+ starboard of path)')
    axes[1].set_ylabel('rudder delta [deg]\n(+ to starboard)')
    axes[1].set_xlabel('time [s]')
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc='best')
    axes[0].set_title('Fig. 8: cross-track error and rudder angle')
    return _save(fig, out_dir, 'fig8_cte_rudder.png')


def _save(fig: 'plt.Figure', out_dir: str, name: str) -> str:
    path = os.path.join(out_dir, name)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
