"""``squeal simulate`` on a route: levels, where it squeals, refusals, the default
duration, and the warning when the route leaves the law's range."""
import subprocess
import sys

import pytest


def test_simulate_warns_when_the_route_leaves_the_laws_range(tmp_path):
    """A full-size curve drives the default stick/slip law far beyond its range: one warning
    line that names the law, the V and where the route reaches it."""
    fast = tmp_path / 'fast.yaml'
    fast.write_text('route:\n  parameters: {operation.mode: curve, operation.wheelbase: 2.5}\n'
                    '  segments: [{type: straight, length: 1.0}, {type: curve, length: 5.0, '
                    'radius: 100}]\n  speed: [[0, 5.0]]\n')
    cmd = [sys.executable, '-m', 'squeal_ros.cli', 'simulate', '--duration', '0.3',
           '--route', str(fast), '--json']
    res = subprocess.run(cmd, capture_output=True, text=True)
    warnings = [line for line in res.stderr.splitlines() if 'warning' in line]
    assert len(warnings) == 1, res.stderr
    assert 'route reaches V = 0.125 m/s at t = 0.2' in warnings[0]
    assert 'friction.law stick_slip diverges' in warnings[0]
    ok = subprocess.run(cmd[:-2] + ['config/route_tight_curve.yaml', '--json'],
                        capture_output=True, text=True, check=True)
    assert 'warning' not in ok.stderr


def test_simulate_route_cli_reports_levels_and_refuses_bad_routes(tmp_path):
    cmd = [sys.executable, '-m', 'squeal_ros.cli', 'simulate', '--duration', '0.5',
           '--route', 'config/route_tight_curve.yaml', '--json']
    out = subprocess.run(cmd, capture_output=True, text=True, check=True)
    import json
    doc = json.loads(out.stdout)
    assert doc['status'] == 'squeal' and doc['mode'] == [3, 1]
    bad = tmp_path / 'bad.yaml'
    bad.write_text('route:\n  parameters: {operation.mode: curve, operation.wheelbase: 0.02}\n'
                   '  segments: [{type: curve, length: 1.0, radius: 0}]\n  speed: [[0, 1]]\n')
    res = subprocess.run(cmd[:-3] + ['--route', str(bad)], capture_output=True, text=True)
    assert res.returncode == 2
    assert res.stderr.strip().count('\n') == 0
    assert 'route segments[0].radius' in res.stderr and 'Traceback' not in res.stderr


@pytest.mark.parametrize('route, crossings', [
    ('config/route_tight_curve.yaml', (0.221, 0.779)),
    ('config/rig_sweep.yaml', (0.178, 1.822)),
])
def test_simulate_route_json_says_where_it_squeals(route, crossings):
    """One squeal interval, from where V crosses F0/|Gamma| = 10.7 um/s (the rest state
    leaves the stick band; README, Routes) to the ring-down after the way back below it."""
    cmd = [sys.executable, '-m', 'squeal_ros.cli', 'simulate', '--duration', '2.2',
           '--route', route, '--json']
    import json
    doc = json.loads(subprocess.run(cmd, capture_output=True, text=True, check=True).stdout)
    (iv,) = doc['route_squeal']
    window = 0.05
    assert crossings[0] - window < iv['start_s'] < crossings[0] + 2 * window
    assert crossings[1] < iv['end_s'] < crossings[1] + 0.15
    assert iv['mode'] == [3, 1] and iv['level_db'] > 85
    assert iv['max_crabbing_speed_m_per_s'] > 10.7e-6
    if 'tight' in route:
        assert iv['min_radius_m'] == pytest.approx(0.5)
        assert 0.0 < iv['start_position_m'] < iv['end_position_m']
    else:
        assert 'min_radius_m' not in iv


def test_a_route_sets_the_default_duration_and_without_one_duration_is_required():
    cmd = [sys.executable, '-m', 'squeal_ros.cli', 'simulate', '--route',
           'config/rig_sweep.yaml', '--json']
    import json
    doc = json.loads(subprocess.run(cmd, capture_output=True, text=True, check=True).stdout)
    assert doc['duration_s'] == pytest.approx(2.0, abs=1e-5)      # the ramp's last point
    res = subprocess.run(cmd[:4] + ['--json'], capture_output=True, text=True)
    assert res.returncode == 2 and res.stderr.count('\n') == 1
    assert '--duration: is missing' in res.stderr and '--route' in res.stderr
