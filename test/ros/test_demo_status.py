"""The demo's status line on the tram example vehicle along config/route_tram_curve.yaml
says what ``squeal assess`` says for the same point (R = 25 m, 15 km/h): squeal in the
(1,1) mode at its frequency, the A-weighted level at the receiver, in m and km/h."""
import gc
import os
import re
from types import SimpleNamespace

import pytest

from conftest import ROOT, next_domain_id

TRAM = os.path.join(ROOT, 'config', 'vehicles', 'tram_example.yaml')
ROUTE = os.path.join(ROOT, 'config', 'route_tram_curve.yaml')
#: in the route's curve (2 m to 10 m at 4.1666667 m/s: 0.48-2.4 s) the tone is steady
#: after 1 s; the lines end 0.3 s before the curve does (the route node's state may run
#: ahead of the last velocity block the monitor took)
STEADY = (1.0, 2.1)
LINE = re.compile(r't = +(?P<t>[\d.]+) s \| at +(?P<s>[\d.]+) m, R +(?P<R>[\d.]+) m, '
                  r'U +(?P<U>[\d.]+) km/h, V +(?P<V>[\d.]+) m/s \| +(?P<f>[\d.]+) Hz +'
                  r'(?P<LA>[\d.]+) dB\(A\) mode \((?P<m>\d),(?P<n>\d)\) \| (?P<verdict>\w+)')


@pytest.fixture(scope='module')
def assessed():
    from squeal_ros.params.vehicle import load_vehicle
    from squeal_ros.studies.assess import assess
    return assess(load_vehicle(TRAM), 25.0, 15 / 3.6, measures=False)


@pytest.fixture
def tram_context():
    """An rclpy context whose nodes all take ``vehicle.file`` (as ``squeal demo --ros-args
    -p vehicle.file:=...`` gives it)."""
    import rclpy
    from rclpy.context import Context
    ctx = Context()
    rclpy.init(context=ctx, domain_id=next_domain_id(),
               args=['demo', '--ros-args', '-p', f'vehicle.file:={TRAM}'])
    yield ctx
    gc.collect()
    rclpy.try_shutdown(context=ctx)


def test_the_tram_demo_status_line_reports_what_assess_reports(tram_context, assessed, capsys):
    from squeal_ros.nodes.demo import run_demo
    assert assessed['squeal'] and assessed['mode']['m'] == 1 and assessed['mode']['n'] == 1
    run_demo(SimpleNamespace(strategy='friction_modifier', duration=2.3, control_on=5.0,
                             control_off=6.0, plot=None, noise_psd=0.0, route=ROUTE),
             context=tram_context)
    out = capsys.readouterr().out
    lines = [ln for ln in out.splitlines() if ln.startswith('t = ')]
    assert lines and not any(' mm,' in ln or 'um/s' in ln for ln in lines), out
    steady = [m for m in map(LINE.match, lines) if m and STEADY[0] <= float(m['t']) <= STEADY[1]]
    assert len(steady) >= 2, out
    for m in steady:
        assert m['verdict'] == 'SQUEAL' and (m['m'], m['n']) == ('1', '1'), m.group(0)
        assert float(m['f']) == pytest.approx(assessed['frequency_hz'], abs=1.0)
        assert float(m['LA']) == pytest.approx(assessed['sound_level_dba'], abs=1.0)
        assert float(m['R']) == pytest.approx(25.0)
        assert float(m['U']) == pytest.approx(15.0, abs=0.05)
        assert float(m['V']) == pytest.approx(assessed['conditions']['crabbing_speed_m_per_s'],
                                              abs=1e-3)
        assert 2.0 <= float(m['s']) <= 10.0                     # in the curve, in m
