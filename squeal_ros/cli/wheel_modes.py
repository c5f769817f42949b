"""``squeal wheel-modes WHEEL.yaml``: a wheel's modes from its cross-section (axisymmetric FE).

Prints m, family, order within (m, family), nodal circles, f, the axial modal mass at the
contact 1/φ_z² and |g| = φ_z²/ω; ``--json`` the same as a list; ``--plot`` draws the
deformed cross-sections.  The solve is cached on disk (docs/wheels.md).
"""
from __future__ import annotations

import json
import math
import sys


def add_parser(subparsers) -> None:
    """Register the ``wheel-modes`` subcommand."""
    p = subparsers.add_parser('wheel-modes', help="a wheel's modes from its cross-section "
                              '(axisymmetric finite elements)')
    p.add_argument('wheel', metavar='WHEEL.yaml', help='wheel cross-section file')
    p.add_argument('--m-max', type=int, default=None, help='highest nodal-diameter number '
                   '(default: the wheel.m_max default)')
    p.add_argument('--f-max', type=float, default=None, help='highest frequency [Hz] '
                   '(default: the wheel.f_max default)')
    p.add_argument('--json', action='store_true', help='print a JSON list')
    p.add_argument('--plot', metavar='FILE', help='draw the deformed cross-sections (PNG)')
    p.add_argument('--force', action='store_true',
                   help='overwrite an existing --plot file (default: refused)')
    p.set_defaults(func=run)


def _rows(wm) -> list[dict]:
    rows = []
    for md in sorted(wm.modes, key=lambda x: x.frequency_hz):
        rows.append({'m': md.m, 'family': md.family, 'order': md.order, 'rank': md.rank,
                     'nodal_circles': md.nodal_circles, 'frequency_hz': md.frequency_hz,
                     'energy_fractions': dict(zip(('radial', 'circumferential', 'axial'),
                                                  md.energy_fractions, strict=False)),
                     'modal_mass_kg': md.modal_mass_kg if math.isfinite(md.modal_mass_kg)
                     and md.modal_mass_kg < 1e12 else None,
                     'g_abs_m_per_n_s': abs(md.g),
                     'contact_shape': dict(zip(('r', 'theta', 'z'), md.contact_shape,
                                               strict=False)),
                     'axle_coupled': md.axle_coupled})
    return rows


def run(args) -> int:
    """Solve (or load) and print; returns the exit status."""
    from squeal_ros.model.wheel_modes import wheel_modes
    from squeal_ros.model.wheel_section import load_section
    from squeal_ros.params import ParameterError, defaults
    base = defaults('model')
    m_max = base['wheel.m_max'] if args.m_max is None else args.m_max
    f_max = base['wheel.f_max'] if args.f_max is None else args.f_max
    if not 0 <= m_max <= 40:
        raise ParameterError('--m-max', f'{m_max}; allowed: [0, 40]')
    if not 0 < f_max <= 1e5:
        raise ParameterError('--f-max', f'{f_max:g} Hz; allowed: (0, 1e5] Hz')
    if args.plot:
        from squeal_ros.io.paths import PLOT_SUFFIXES, check_output_file
        check_output_file(args.plot, '--plot', PLOT_SUFFIXES, overwrite=args.force)
    section = load_section(args.wheel)
    wm = wheel_modes(section, m_max, f_max)
    rows = _rows(wm)
    if args.plot:
        from squeal_ros.io.wheel_plot import plot_wheel_modes
        drawn = plot_wheel_modes(wm, args.plot, title=args.wheel)
        if drawn < len(wm.modes):
            print(f'squeal: note: {args.plot} draws the lowest {drawn} of the {len(wm.modes)} '
                  'modes (one figure holds no more)', file=sys.stderr)
    if args.json:
        print(json.dumps(rows, indent=2))
        return 0
    lv = wm.refinement['levels'][-1]
    print(f'{args.wheel}: {len(rows)} modes, m = 0..{m_max}, f <= {f_max:g} Hz; mesh '
          f"h = {lv['h_m'] * 1e3:.3g} mm (corners {wm.refinement['corner_h_m'] * 1e3:.2g} mm), "
          f"{lv['nodes']} nodes, last refinement changed f by {_pct(lv['change'])}"
          + ('' if wm.refinement['converged'] else ' (NOT converged)'))
    print(f"{'m':>3} {'family':<16} {'order':>5} {'circles':>7} {'f [Hz]':>9} "
          f"{'shares r/th/z':>15} {'m_c [kg]':>9} {'|g| [m/(N s)]':>13}")
    for r in rows:
        e = r['energy_fractions']
        mass = '-' if r['modal_mass_kg'] is None else f"{r['modal_mass_kg']:.3g}"
        circ = '-' if r['nodal_circles'] is None else str(r['nodal_circles'])
        flag = '  axle-coupled' if r['axle_coupled'] else ''
        print(f"{r['m']:>3} {r['family']:<16} {r['order']:>5} {circ:>7} "
              f"{r['frequency_hz']:>9.1f} {e['radial']:>5.2f}/{e['circumferential']:.2f}/"
              f"{e['axial']:.2f} {mass:>9} {r['g_abs_m_per_n_s']:>13.3g}{flag}")
    if any(r['axle_coupled'] for r in rows):
        print('axle-coupled: m = 0 and 1 on a clamped bore couple with the axle; not reliable')
    return 0


def _pct(change) -> str:
    return '-' if change is None else f'{100 * change:.3f} %'
