"""
The benchmark against earlier commits of this repository (a developer tool: tools/bench).

Each earlier commit's ``src`` and ``config`` are taken out of the git history into a temporary
folder (:func:`previous_tree`) and measured in a process of their own with that tree's sources
first on the path (:func:`run_in`), alternated with the same measurement of the tree under
test; the snippets read both layouts (before ship_mission: ``mission_tools``). Nothing is
measured for a commit where there is no git history (a source archive).
"""

import glob
import json
import os
import shutil
import subprocess
import sys
import tempfile

#: This folder (tools/bench): in the git checkout whose history holds the commits.
HERE = os.path.dirname(os.path.abspath(__file__))

#: The commits the figures are compared with: the release before the single ship slowed down,
#: and the code before this laboratory work.
PREVIOUS = {'batch': 'c47665b', 'fleet': '250f29d', 'campaign': '250f29d',
            'campaign_against': '125f8f9'}

#: Measurements run in a subprocess on the tree under test (the same code for both trees).
BATCH_CODE = """
import json, sys, time
try:                     # the layout before ship_mission (c47665b)
    from mission_tools.batch import run_batch
    from mission_tools.mission import load_config
except ImportError:
    from ship_mission.closed_loop import run_batch
    from ship_mission.suite_config import load_config
cfg = load_config('paper_straight')
best = 1e9
for _ in range(int(sys.argv[1])):
    t0 = time.process_time()
    ts = run_batch(cfg)
    best = min(best, time.process_time() - t0)
print(json.dumps({'step_us': best / len(ts) * 1e6, 'steps': len(ts)}))
"""

FLEET_CODE = """
import json, sys, time
from ship_mission.fleet import run_fleet
from ship_mission.suite_config import load_config
out = {}
for n in [int(v) for v in sys.argv[1].split(',')]:
    cfgs = [load_config('paper_straight', {'ship_sim': {
        'psi0_deg': float(10 * (i % 9)), 'y0': float(i % 7), 'current_speed': 0.05 * (i % 5),
        'current_direction_deg': float(30 * (i % 4))}}) for i in range(n)]
    t0 = time.process_time()
    series = run_fleet(cfgs, columns=('t', 'x', 'y', 'psi'), time_limit=60.0)
    cpu = time.process_time() - t0
    out[str(n)] = sum(len(ts) for ts in series) / cpu
print(json.dumps(out))
"""

CAMPAIGN_CODE = """
import json
from ship_lab.bench import bench_campaign
print(json.dumps(bench_campaign()))
"""


def previous_tree(commit: str) -> str | None:
    """
    Check the ``src`` folder of ``commit`` out of the git history into a temporary folder.

    :returns: the folder, or None when there is no git history with that commit here
    """
    try:
        top = subprocess.run(['git', '-C', HERE, 'rev-parse', '--show-toplevel'],
                             capture_output=True,
                             text=True, check=True, timeout=30).stdout.strip()
        tree = tempfile.mkdtemp(prefix='vf-bench-%s-' % commit)
        archive = subprocess.run(['git', '-C', top, 'archive', commit, 'src', 'config'],
                                 capture_output=True, check=True, timeout=120).stdout
        subprocess.run(['tar', '-x', '-C', tree], input=archive, check=True, timeout=120)
    except (OSError, subprocess.SubprocessError):
        return None
    return tree


def _remove(tree: str | None) -> None:
    """Remove a folder of :func:`previous_tree` (None: nothing)."""
    if tree is not None:
        shutil.rmtree(tree, ignore_errors=True)


def run_in(tree: str | None, code: str, *args: str, timeout: float = 1800.0) -> dict:
    """
    Run a measurement snippet on ``tree``'s sources (None: the installed code) in a process.

    With None the benchmark's own folder is on the path too (``import bench``).
    """
    env = dict(os.environ)
    if tree is None:
        env['PYTHONPATH'] = os.pathsep.join([HERE, env.get('PYTHONPATH', '')])
    else:
        paths = sorted(glob.glob(os.path.join(tree, 'src', '*', '')))
        env['PYTHONPATH'] = os.pathsep.join(paths + [env.get('PYTHONPATH', '')])
        env['VF_SCENARIO_PATH'] = os.path.join(tree, 'config', 'scenarios')
    proc = subprocess.run([sys.executable, '-c', code, *args], env=env, capture_output=True,
                          text=True, timeout=timeout)
    if proc.returncode != 0:
        raise RuntimeError('bench: measurement on %s failed: %s' % (
            tree or 'the installed code', (proc.stderr.strip().splitlines() or ['?'])[-1]))
    return json.loads(proc.stdout.strip().splitlines()[-1])


def bench_batch_against(commit: str = PREVIOUS['batch'], rounds: int = 3) -> dict[str, float]:
    """CPU time per control step of run_batch here and at ``commit``, alternated (best of)."""
    tree = previous_tree(commit)
    best = {'here': float('inf'), 'then': float('inf')}
    try:
        for _ in range(rounds):
            best['here'] = min(best['here'], run_in(None, BATCH_CODE, '2')['step_us'])
            if tree is not None:
                best['then'] = min(best['then'], run_in(tree, BATCH_CODE, '2')['step_us'])
    finally:
        _remove(tree)
    out = {'batch_cpu_step_us': best['here']}
    if tree is not None:
        out['batch_cpu_step_us_%s' % commit] = best['then']
    return out


def fleet_previous(sizes: tuple[int, ...], commit: str = PREVIOUS['fleet']) -> dict[str, float]:
    """Ship control steps per CPU second of run_fleet per batch size at ``commit``."""
    tree = previous_tree(commit)
    if tree is None:
        return {}
    try:
        return {'fleet_%d_ship_steps_per_cpu_s_%s' % (int(n), commit): v
                for n, v in run_in(tree, FLEET_CODE, ','.join(str(n) for n in sizes)).items()}
    finally:
        _remove(tree)


CAMPAIGN_SPEC_CODE = """
import json, sys
try:                     # an earlier tree's (its src/ is on the path)
    from ship_lab import bench
except ImportError:      # this tree's: tools/bench
    import bench
spec = bench.LARGE_CAMPAIGN if sys.argv[1] == 'large' else bench.BENCH_CAMPAIGN
print(json.dumps(bench.bench_campaign(spec)))
"""


def bench_campaign_against(commit: str = PREVIOUS['campaign_against'],
                           rounds: int = 2) -> dict[str, float]:
    """
    Both bench campaigns here and at ``commit``, alternated, each in a process of its own.

    Per grid (``campaign_against`` for the 256-run grid, ``campaign_large_against`` for the
    4096-run one) and code (``here`` or the commit): the best of ``rounds`` wall rates and
    CPU rates [ship steps/s], and the 1-minute load average before each first round.
    Nothing for the commit without the git history.
    """
    tree = previous_tree(commit)
    out: dict[str, float] = {}
    try:
        for grid, name in (('small', 'campaign_against'), ('large', 'campaign_large_against')):
            for _ in range(rounds):
                for code, where in (('here', None), (commit, tree)):
                    if code == commit and tree is None:
                        continue
                    key = '%s_%s' % (name, code)
                    out.setdefault(key + '_load', os.getloadavg()[0])
                    r = run_in(where, CAMPAIGN_SPEC_CODE, grid)
                    for k in ('steps_per_s', 'steps_per_cpu_s'):
                        out['%s_%s' % (key, k)] = max(out.get('%s_%s' % (key, k), 0.0),
                                                      r['campaign_' + k])
    finally:
        _remove(tree)
    return out


def bench_campaign_previous(commit: str = PREVIOUS['campaign']) -> dict[str, float]:
    """Run the bench campaign on the code at ``commit`` (nothing without the git history)."""
    tree = previous_tree(commit)
    if tree is None:
        return {}
    try:
        r = run_in(tree, CAMPAIGN_CODE)
    finally:
        _remove(tree)
    return {'%s_%s' % (k, commit): v for k, v in r.items()
            if k in ('campaign_steps_per_s', 'campaign_steps_per_cpu_s')}
