"""The route timeline judges a tone as the run's verdict does: a loud, tonal ring-down at a
stable operating point is no squeal; the squeal in the curve is one.

The tram example vehicle on config/route_tram_curve.yaml: 0.48-2.4 s in the R = 25 m curve
(V = 0.29 m/s, the (1,1) mode grows), then the exit clothoid and the straight (V = 0 from
2.64 s), where every eigenvalue decays and the wheel rings down from 113 dB re 1e-9 m/s,
by 46 dB/s: prominent and loud for over a second, and no squeal.
"""
import json
import os

import numpy as np
import pytest

from squeal_ros.analysis.timeline import SquealTimeline
from squeal_ros.model.route import load_route
from squeal_ros.model.system import build_model
from squeal_ros.params.vehicle import vehicle_file_params
from squeal_ros.runs.pipeline import (
    route_growth_rates,
    route_model,
    route_squeal,
    simulate_run,
    stream_run,
)

from conftest import ROOT
from helpers import run_cli

TRAM = os.path.join(ROOT, 'config', 'vehicles', 'tram_example.yaml')
ROUTE = os.path.join(ROOT, 'config', 'route_tram_curve.yaml')
#: the route's straight starts at 13 m - 2 m = 11 m, at 4.1666667 m/s
STRAIGHT_S = 11.0 / 4.1666667
CURVE_S = (2.0 / 4.1666667, 10.0 / 4.1666667)


@pytest.fixture(scope='module')
def tram():
    model = build_model({**vehicle_file_params(TRAM), 'crabbing_speed': 0.0})
    route = load_route(ROUTE, model.params)
    return route_model(model, route), route


@pytest.fixture(scope='module')
def timelines(tram):
    """One run, two timelines: the verdict's judgement and prominence and level alone."""
    model, route = tram
    judged = SquealTimeline(model.time_step, model.modes,
                            growth_rates=route_growth_rates(model, route))
    plain = SquealTimeline(model.time_step, model.modes)
    stream_run(model, int(round(3.6 / model.time_step)), sinks=(judged, plain), route=route,
               judge=False)
    return judged, plain


def test_the_ring_down_on_the_straight_is_loud_and_tonal_at_a_stable_point(tram, timelines):
    model, route = tram
    _, plain = timelines
    rates = route_growth_rates(model, route)
    _, largest = rates(3.0)
    assert largest < 0                    # on the straight every eigenvalue decays
    assert route.state(3.0).crabbing_speed == 0.0
    # by prominence (>= 10 dB) and level (>= 40 dB) alone the ring-down is squeal
    late = [iv for iv in plain.intervals if iv.start_s >= STRAIGHT_S]
    assert late and max(iv.level_db for iv in late) > 100.0
    assert sum(iv.windows for iv in late) >= 10


def test_the_route_timeline_calls_the_curve_squeal_and_the_ring_down_not(tram, timelines):
    judged, _ = timelines
    assert all(iv.end_s <= STRAIGHT_S + 0.05 for iv in judged.intervals)
    (curve,) = [iv for iv in judged.intervals if iv.mode == (1, 1)]
    assert curve.start_s < CURVE_S[0] + 0.15 and curve.end_s > CURVE_S[1]
    assert curve.frequency_hz == pytest.approx(147.4, abs=1.0)     # docs/railway.md
    assert curve.level_db > 150.0


def test_simulate_run_under_a_route_reports_the_judged_timeline(tram, timelines):
    """``squeal simulate --route``'s route_squeal: the same intervals, with the route's
    position, radius and V."""
    model, route = tram
    judged, _ = timelines
    run = simulate_run(model, int(round(3.6 / model.time_step)), route=route)
    assert [iv.as_dict() for iv in run.timeline.intervals] == \
        [iv.as_dict() for iv in judged.intervals]
    rows = route_squeal(route, run.timeline)
    (row,) = [r for r in rows if r['mode'] == [1, 1]]
    assert row['min_radius_m'] == pytest.approx(25.0)
    assert row['max_crabbing_speed_m_per_s'] == pytest.approx(
        route.state(1.0).crabbing_speed)
    assert all(np.isfinite(r['end_position_m']) and r['end_position_m'] <= 11.3 for r in rows)


def test_a_route_run_that_diverges_reports_blow_ups_and_no_squeal(capsys):
    """The lab disc under the tram's route diverges: its tonal stretch is a blow-up."""
    code, out, _ = run_cli(capsys, 'simulate', '--route', ROUTE, '--duration', '0.8',
                           '--json')
    doc = json.loads(out)
    assert code == 0 and doc['status'] == 'diverged' and doc['divergences'] > 0
    assert doc['route_squeal'] == []
    assert sum(iv['divergences'] for iv in doc['route_blow_ups']) == doc['divergences']
    assert all(iv['mode'] is None for iv in doc['route_blow_ups'])
    code, out, _ = run_cli(capsys, 'simulate', '--route', ROUTE, '--duration', '0.8')
    assert 'route_squeal: none' in out and 'a blow-up: no squeal' in out
