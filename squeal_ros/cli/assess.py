"""``squeal assess VEHICLE.yaml --radius R --speed U [--json]``: does it squeal, what stops it.

The answer of :func:`squeal_ros.studies.assess.assess` in a few lines (or its dict as
JSON).  Radius and speed are written with their unit (``25m``, ``0.025km``, ``inf``;
``15km/h``, ``4.2m/s``).
"""
from __future__ import annotations

import json
import sys

from squeal_ros.params import ParameterError
from squeal_ros.params.units import parse_quantity


def add_parser(subparsers) -> None:
    """Register ``assess`` on the ``squeal`` command's subparsers."""
    p = subparsers.add_parser('assess', help='one wheel of a vehicle in a curve: squeal or '
                              'not, the mode, the level, and what stops it')
    p.add_argument('vehicle', help='vehicle file (see config/vehicles/)')
    p.add_argument('--radius', required=True, metavar='R',
                   help='curve radius with its unit: 25m, 0.025km (inf: straight)')
    p.add_argument('--speed', required=True, metavar='U',
                   help='vehicle speed with its unit: 15km/h, 4.2m/s')
    p.add_argument('--m-min', type=int, default=None, metavar='M',
                   help='FE wheel: use only modes with m >= M (wheel.m_min; 2 leaves out '
                   'the axle-coupled m = 0, 1 modes)')
    p.add_argument('--json', action='store_true', help='print the answer as JSON')


def _kmh(u: float) -> str:
    return f'{u * 3.6:.3g} km/h'


def _mode(m: dict | None) -> str:
    if not m:
        return 'no mode matched'
    family = f", {m['family']}" if m.get('family') else ''
    coupled = ', axle-coupled' if m.get('axle_coupled') else ''
    return f"mode (m={m['m']}, n={m['n']}{family}{coupled})"


def _check(c: dict) -> str:
    return 'quiet' if c.get('quiet') else 'NOT quiet: the measure is not confirmed'


def _measure_line(m: dict) -> str:
    kind, value = m['measure'], m['value']
    if kind == 'radius':
        if value == 'none':
            return f'radius:            none up to R = {m["searched"][1]:g} m'
        again = (f'; squeals again at R = {m["squeals_again_at"]:.4g} m'
                 if 'squeals_again_at' in m else '')
        return (f'radius:            quiet above R = {value:.4g} m (checked at '
                f'{m["applied"]:.4g} m: {_check(m["check"])}){again}')
    if kind == 'speed':
        lo, hi = m['searched']
        if value == 'none':
            return f'speed:             none from {_kmh(lo)} to {_kmh(hi)}'
        spans = ', '.join(f'{_kmh(a)} to {_kmh(b)}' for a, b in value)
        return (f'speed:             quiet from {spans} (searched {_kmh(lo)} to {_kmh(hi)}; '
                f'checked at {_kmh(m["applied"])}: {_check(m["check"])})')
    if kind == 'friction_set':
        if value == 'none':
            tried = ', '.join(m['searched']) or 'no other set'
            return f'friction set:      none (tried: {tried})'
        return f'friction set:      {", ".join(value)} (checked: {_check(m["check"])})'
    if value == 'none':
        return f'wheel loss factor: none up to eta (damping ratio) = {m["searched"][1]:g}'
    return (f'wheel loss factor: eta (damping ratio) above {value:.3g}, every mode (checked at '
            f'{m["applied"]:.3g}: {_check(m["check"])})')


def report_lines(r: dict) -> list[str]:
    """The answer of :func:`~squeal_ros.studies.assess.assess` as text lines."""
    radius = 'straight' if r['radius_m'] is None else f"R = {r['radius_m']:.4g} m"
    where = (f"{r['vehicle']}, {r['wheel']['axle']} {r['wheel']['side']} wheel, {radius}, "
             f"U = {_kmh(r['speed_m_per_s'])} ({r['speed_m_per_s']:.3g} m/s), friction "
             f"{r['friction_set']}")
    lines = [f"squeal: {'YES' if r['squeal'] else 'no'} - {where}"]
    td = r['time_domain']
    if r['squeal']:
        tonal = '' if td['tonal'] else '; several tones, none prominent'
        lines.append(f"  limit cycle: {_mode(r['mode'])} at {r['frequency_hz']:.1f} Hz, "
                     f"{r['sound_level_dba']:.1f} dB(A) at {r['receiver_distance_m']:g} m "
                     f"(time-domain run {td['duration_s']:.2f} s{tonal})")
    grow = r['unstable_modes']
    if grow:
        listed = ', '.join(f"({u['m']},{u['n']}){'*' if u.get('axle_coupled') else ''} "
                           f"{u['frequency_hz']:.0f} Hz {u['growth_rate_per_s']:+.0f}/s"
                           for u in grow)
        lines.append(f'  stability: {len(grow)} mode(s) grow: {listed}')
    else:
        lines.append(f"  stability: no mode grows (largest growth rate "
                     f"{r['max_growth_rate_per_s']:+.3g} 1/s)")
    if r.get('axle_coupled_note'):
        lines.append(f"  * {r['axle_coupled_note']}")
    if r['stability_and_run_disagree']:
        state = td['status'] if td else 'not run'
        lines.append(f'  note: stability and the time-domain run disagree (run: {state})')
    c, k = r['contact'], r['conditions']
    lines.append(f"  contact: a = {c['semi_axis_a_m'] * 1e3:.3g} mm, b = "
                 f"{c['semi_axis_b_m'] * 1e3:.3g} mm (a/b {c['a_over_b']:.3g}); psi = "
                 f"{k['angle_of_attack_mrad']:.3g} mrad, V = {k['crabbing_speed_m_per_s']:.3g} "
                 f"m/s, s_x = {k['longitudinal_creepage']:.3g}, dF/dv = "
                 f"{k['slope_n_s_per_m']:+.4g} N s/m at rest")
    if r['squeal']:
        lines.append('what stops it (each from stability, checked by one time-domain run):')
        lines += [f'  {_measure_line(m)}' for m in r['measures']]
    lines.append(f"the model leaves out: {r['leaves_out']}")
    return lines


def run(args) -> int:
    """Run ``squeal assess``; returns the exit status (bad input raises ParameterError)."""
    from squeal_ros.analysis.verdict import finite_or_none
    from squeal_ros.params.vehicle import load_vehicle
    from squeal_ros.studies.assess import assess
    radius = parse_quantity(args.radius, 'length', '--radius', allow_inf=True)
    speed = parse_quantity(args.speed, 'speed', '--speed')
    if not radius > 0:
        raise ParameterError('--radius', f'{args.radius!r}; allowed: > 0 (inf: straight)')
    if not speed > 0:
        raise ParameterError('--speed', f'{args.speed!r}; allowed: > 0')
    vehicle = load_vehicle(args.vehicle)
    if args.m_min is not None:
        vehicle = vehicle.with_params({'wheel.m_min': args.m_min}, '--m-min')
    result = assess(vehicle, radius, speed)
    if args.json:
        print(json.dumps(finite_or_none(result), indent=2))
    else:
        print('\n'.join(report_lines(result)))
    for note in result['warnings']:
        print(f'squeal: warning: {note}', file=sys.stderr)
    return 0
