"""``squeal simulate``: a streamed offline run and its verdict.

``simulate`` checks every output path first, then streams the run
(:func:`squeal_ros.runs.pipeline.simulate_run`): memory stays bounded whatever the
duration, the run file grows chunk by chunk, and Ctrl-C leaves a valid file
holding what was simulated.  ``squeal analyze`` reads a run file back in bounded
memory and reports the same ``status``.
"""
from __future__ import annotations

import math
import os
import shutil
from pathlib import Path

from squeal_ros.params import ParameterError

from .common import (add_param_args, block_duration, model_of, print_summary, warn,
                     warn_law_range)

#: exit status of a run stopped by Ctrl-C (128 + SIGINT, as shells report it)
EXIT_INTERRUPTED = 130
RUN_SUFFIXES = ('.h5', '.hdf5')
#: a run expected to take longer than this in wall time [s] is warned about (one line,
#: with the expected time): a duration typed with a few zeros too many
WARN_WALL_S = 3600.0


def add_parser(subparsers) -> None:
    """The ``simulate`` subcommand and its options."""
    p = subparsers.add_parser('simulate', help='run the iteration offline')
    add_param_args(p)
    p.add_argument('--duration', type=float, default=None, metavar='S',
                   help='simulated time [s]; with --route, default: the route\'s length')
    p.add_argument('--out', metavar='RUN.h5',
                   help='HDF5 run file written as the run streams: velocity, friction_force '
                   '(SI), divergences, params, modes; t = t0 + k*time_step')
    p.add_argument('--store-time', action='store_true',
                   help='also store the time column t (8 more bytes per sample)')
    p.add_argument('--plot', metavar='RUN.png', help='plot time history, spectrogram, spectrum')
    p.add_argument('--wav', metavar='RUN.wav', help='48 kHz WAV: contact velocity normalised '
                   'to its peak, or with --wav-full-scale the sound pressure at the receiver')
    p.add_argument('--wav-full-scale', type=float, metavar='PA', default=None,
                   help='absolute WAV calibration: this sound pressure [Pa] is digital full '
                   'scale (e.g. 20); a quiet run then sounds quiet')
    p.add_argument('--route', metavar='ROUTE.yaml', help='operating conditions over time '
                   '(track segments and speed, or a rig misalignment ramp)')
    p.add_argument('--progress', action='store_true',
                   help='progress as log lines on stderr, one every 10 s (the bar is drawn '
                   'only on a terminal)')
    p.add_argument('--force', action='store_true',
                   help='overwrite existing --out, --plot and --wav files (default: refused)')
    p.add_argument('--kernel', choices=('fast', 'reference'), default='fast',
                   help='fast = the compiled (numba) loop (default); reference = the plain '
                   'Python loop it is tested against (about 100x slower)')


def check_outputs(args, samples: int, model) -> None:
    """Refuse unwritable --out/--plot/--wav paths, existing ones without ``--force``, and
    a --out the disk cannot hold."""
    from squeal_ros.io.paths import PLOT_SUFFIXES, check_output_file
    from squeal_ros.io.runfile import BYTES_PER_SAMPLE
    force = bool(getattr(args, 'force', False))
    outs = [os.path.abspath(p) for p in (args.out, args.plot, args.wav) if p]
    if len(set(outs)) < len(outs):
        raise ParameterError('--out', 'two outputs (--out, --plot, --wav) name the same '
                             'file; allowed: distinct files')
    if args.out:
        p = Path(args.out)
        if p.suffix.lower() == '.npz':
            raise ValueError(f'--out: {p.name}: runs are written as HDF5 (.h5), chunk by '
                             'chunk; allowed: a .h5 file (see docs/runfiles.md)')
        check_output_file(args.out, '--out', RUN_SUFFIXES, overwrite=force)
        columns = 2 + len(model.modes.observers) + (model.feedback is not None) \
            + bool(getattr(args, 'store_time', False))
        need = samples * BYTES_PER_SAMPLE * columns / 2
        free = shutil.disk_usage(p.parent if str(p.parent) else '.').free
        if need > 0.95 * free:
            raise ValueError(f'--out: the run needs about {need / 1e9:.3g} GB '
                             f'({columns} float64 columns), {p.parent or "."} has '
                             f'{free / 1e9:.3g} GB free')
    if args.plot:
        check_output_file(args.plot, '--plot', PLOT_SUFFIXES, overwrite=force)
    if args.wav:
        check_output_file(args.wav, '--wav', ('.wav',), overwrite=force)


def _wav_full_scale(args) -> float | None:
    """The checked ``--wav-full-scale`` [Pa], or None."""
    full_scale = getattr(args, 'wav_full_scale', None)
    if full_scale is not None and not args.wav:
        raise ParameterError('--wav-full-scale', 'sets the scale of --wav, which is not given; '
                             'allowed: with --wav FILE')
    if full_scale is not None and not (math.isfinite(full_scale) and full_scale > 0):
        raise ParameterError('--wav-full-scale', f'{full_scale} Pa; allowed: (0, inf) Pa')
    return full_scale


def run(args) -> int:
    """Run, stream, judge; see the module docstring."""
    if args.duration is None and not args.route:
        raise ParameterError('--duration', 'is missing; allowed: a simulated time > 0 s (or '
                             '--route FILE, whose length is the default)')
    model = model_of(args)
    from squeal_ros.analysis.stream import MIN_SAMPLES
    from squeal_ros.analysis.verdict import silence
    from squeal_ros.io.progress import Progress
    from squeal_ros.runs.pipeline import route_chunk, route_model, route_summary, simulate_run
    route = None
    if getattr(args, 'route', None):
        from squeal_ros.model.route import load_route
        route = load_route(args.route, model.params)
        if args.duration is None:            # the route's own length
            args.duration = route.duration
    if not (math.isfinite(args.duration) and args.duration > 0):
        raise ParameterError('--duration', f'{args.duration} is not allowed; allowed: (0, inf) s')
    samples = int(round(args.duration / model.time_step))
    if samples < MIN_SAMPLES:
        raise ParameterError('--duration', f'{args.duration:g} s is {samples} samples at '
                             f'time_step {model.time_step:g} s, too short to judge; allowed: '
                             f'>= {MIN_SAMPLES * model.time_step:.3g} s ({MIN_SAMPLES} samples)')
    check_outputs(args, samples, model)
    if route is not None:
        model = route_model(model, route)
    warn_law_range(model, route, args.duration)
    full_scale = _wav_full_scale(args)
    progress = Progress(f'simulating {args.duration:g} s', log=args.progress,
                        warn_total_s=WARN_WALL_S)
    try:
        run_ = simulate_run(model, samples, kernel=args.kernel, route=route,
                            route_samples=route_chunk(model.time_step, block_duration(args)),
                            out=args.out, store_time=args.store_time, plot=bool(args.plot),
                            wav=args.wav, full_scale=full_scale, progress=progress)
    finally:
        progress.close()
    outcome, analyzer, plot_digest, wav = run_.outcome, run_.analyzer, run_.plot_digest, \
        run_.wav
    summary = outcome.summary
    summary['integration'] = model.integration      # the iteration scheme
    summary.update(run_.levels)                     # as every sweep case
    if summary.get('status') == 'diverged':
        summary['level_note'] = ('the run diverged: level_db, frequency_hz and mode describe '
                                 'the final window of a blow-up or of a reset after one, not '
                                 'a squeal')
    summary = silence(summary)
    if run_.timeline is not None:
        summary.update(route_summary(route, run_.timeline))
    if wav is not None and full_scale is not None:
        lsb = full_scale / 32768.0           # one step of 16-bit PCM
        if wav.peak > full_scale:
            warn(f'warning: sound pressure peaks at {wav.peak:.3g} Pa, above --wav-full-scale '
                 f'{full_scale:g} Pa: the WAV clips')
        elif wav.peak < lsb:
            warn(f'warning: sound pressure peaks at {wav.peak:.3g} Pa, below one 16-bit step '
                 f'({lsb:.3g} Pa) of --wav-full-scale {full_scale:g} Pa: the WAV is silent '
                 '(as the receiver would hear it); for a file to listen to, omit '
                 '--wav-full-scale (normalised to the peak)')
    held = f'{args.out} holds the {outcome.duration:.6g} s simulated' if args.out else \
        'nothing was saved (no --out)'
    if outcome.interrupted:
        warn(f'interrupted (Ctrl-C) at t = {outcome.duration:.6g} s of {args.duration:g} s; '
             f'{held}' + (f'; squeal analyze {args.out} judges it' if args.out else ''))
        return EXIT_INTERRUPTED
    if outcome.stopped:
        warn(f'stopped at the first divergence, t = {outcome.duration:.6g} s '
             f'(divergence_policy: stop); {held}')
    if args.plot:
        _plot(args.plot, analyzer, plot_digest, model.modes, summary)
    print_summary(summary, args.json)
    return 0


def _plot(path, analyzer, digest, modes, summary) -> None:
    from squeal_ros.analysis.stream import MIN_SAMPLES
    from squeal_ros.io.titles import run_title
    if analyzer.samples < MIN_SAMPLES:
        warn(f'--plot: {analyzer.samples} samples are too few to plot (need {MIN_SAMPLES}); '
             f'{path} not written')
        return
    verdict = analyzer.verdict()
    title = run_title(summary)
    if analyzer.held_whole:
        from squeal_ros.io.plotting import plot_run
        t, v, F = analyzer.record()
        plot_run(path, t, v, F, modes=modes, verdict=verdict, title=title)
    else:
        from squeal_ros.io.stream_plot import plot_stream
        plot_stream(path, analyzer, digest, modes=modes, verdict=verdict, title=title)
