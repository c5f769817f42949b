"""``squeal stability``: linear stability about the slip branch per mode, or the
gain-delay map of the built-in feedback (``--map``)."""
from __future__ import annotations

import json

import numpy as np

from squeal_ros.params import ParameterError

from .common import add_param_args, model_of, warn_law_range


def add_parser(subparsers) -> None:
    """The ``stability`` subcommand and its options."""
    p = subparsers.add_parser('stability', help='linear stability about the slip branch, per mode')
    add_param_args(p)
    p.add_argument('--method', choices=('discrete', 'continuous'), default='discrete',
                   help='discrete = the iteration at time_step (default); continuous = dt -> 0')
    p.add_argument('--map', action='store_true',
                   help='gain-delay stability map of the built-in feedback (feedback.* points)')
    p.add_argument('--gains', default='0:30000:7', metavar='LO:HI:N',
                   help='feedback gains for --map [N s/m] (default 0:30000:7)')
    p.add_argument('--delays', default='0:0.0002:6', metavar='LO:HI:N',
                   help='feedback delays for --map [s] (default 0:0.0002:6)')


def _grid(text: str, name: str) -> np.ndarray:
    try:
        lo, hi, n = text.split(':')
        values = np.linspace(float(lo), float(hi), int(n))
    except ValueError:
        raise ParameterError(name, f'{text!r} is not LO:HI:N; allowed: e.g. 0:30000:7') from None
    if not (1 <= len(values) <= 200 and np.all(np.isfinite(values))):
        raise ParameterError(name, f'{text!r}: allowed: 1 to 200 finite values')
    return values


def _cmd_stability_map(args, model) -> int:
    from squeal_ros.model.stability import stability_map
    gains, delays = _grid(args.gains, '--gains'), _grid(args.delays, '--delays')
    if np.any(delays < 0):
        raise ParameterError('--delays', 'allowed: delays >= 0 s')
    from squeal_ros.io.progress import Progress
    progress = Progress('stability map', len(gains) * len(delays), 'points')
    try:
        growth, labels = stability_map(model, gains, delays, progress=progress)
    finally:
        progress.close()
    if args.json:
        print(json.dumps({'gains_n_s_per_m': gains.tolist(), 'delays_s': delays.tolist(),
                          'max_growth_rate_per_s': growth.tolist(), 'unstable_mode': labels},
                         indent=2))
        return 0
    print('largest growth rate [1/s] with built-in feedback (rows: gain K [N s/m], '
          'columns: delay [us]); * = unstable')
    print(f"{'K':>10} " + ' '.join(f'{d * 1e6:>10.1f}' for d in delays))
    for K, row in zip(gains, growth, strict=True):
        print(f'{K:>10.0f} ' + ' '.join(f"{g:>9.0f}{'*' if g > 0 else ' '}" for g in row))
    return 0


def run(args) -> int:
    from squeal_ros.analysis.verdict import finite_or_none
    from squeal_ros.model.margins import margins
    from squeal_ros.model.stability import effective_slope, operating_point
    model = model_of(args)
    warn_law_range(model)          # operation.* may give a V the law is not meant for
    if args.map:
        return _cmd_stability_map(args, model)
    try:
        found = margins(model, method=args.method)
    except RuntimeError as err:          # the slope overdamps a mode: no mode to report
        raise ValueError(f'stability: at the operating point v* = {operating_point(model):.4g}'
                         f' m/s the friction slope dF/dv = {effective_slope(model):.6g} N s/m '
                         f'overdamps a mode ({err}); allowed: an operating point where every '
                         'mode rings (crabbing_speed, friction.rolling_speed or operation.*)'
                         ) from None
    rows = [{'m': r.stability.m, 'n': r.stability.n, 'frequency_hz': r.stability.frequency_hz,
             'growth_rate_per_s': r.stability.growth_rate_per_s,
             'critical_gamma_n_s_per_m': r.critical_gamma,
             'critical_loss_factor': r.critical_loss_factor,
             'critical_slope_n_s_per_m': r.critical_slope,
             'stable_up_to_slope_n_s_per_m': r.stable_up_to}
            for r in found]
    if model.modes.family is not None:      # FE wheel: n is the rank within m
        for j, r in enumerate(rows):
            r['mode'] = model.modes.name(j)
    slope = effective_slope(model)
    if args.json:
        print(json.dumps(finite_or_none({'method': args.method, 'integration': model.integration,
                                         'slope_n_s_per_m': slope, 'modes': rows}), indent=2))
        return 0
    print(f'linearised about v* = {operating_point(model):.4g} m/s: dF/dv = {slope:.6g} N s/m, '
          f'method {args.method}' + (f' (integration {model.integration})'
                                     if args.method == 'discrete' else ''))
    print(f"{'m':>3} {'n':>3} {'f [Hz]':>10} {'growth [1/s]':>13}  {'state':<8} "
          f"{'gamma_c [N s/m]':>15} {'eta_c':>8} {'dF/dv_c [N s/m]':>15}")
    for r in rows:
        unstable = r['growth_rate_per_s'] > 0
        g, e = r['critical_gamma_n_s_per_m'], r['critical_loss_factor']
        gc = f'{g:>15.1f}' if np.isfinite(g) else f"{'-' if not unstable else 'n/a':>15}"
        ec = (f'{e:>8.4g}' if np.isfinite(e) else f"{'-' if not unstable else '> 1':>8}")
        c, up = r['critical_slope_n_s_per_m'], r['stable_up_to_slope_n_s_per_m']
        sc = (f'{c:>15.1f}' if np.isfinite(c) else f"{'at 0':>15}" if up == 0
              else f"{'> ' + format(up, 'g'):>15}")
        print(f"{r['m']:>3} {r['n']:>3} {r['frequency_hz']:>10.1f} "
              f"{r['growth_rate_per_s']:>13.1f}  {'UNSTABLE' if unstable else 'stable':<8} "
              f"{gc} {ec} {sc}" + (f"  {r['mode']}" if 'mode' in r else ''))
    if any(r['growth_rate_per_s'] > 0 for r in rows):
        print('gamma_c: an unstable mode is stable for friction.gamma below it (linear and '
              'stick_slip laws); eta_c: stable for its loss factor above it (others kept)')
    print('dF/dv_c: the mode grows when the law\'s slope dF/dv at the operating point exceeds '
          'it, whatever the law ("> X": stable up to X, beyond which a mode is overdamped '
          'and the modes no longer pair; "at 0": grows already at dF/dv = 0)')
    return 0
