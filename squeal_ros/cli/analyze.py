"""``squeal analyze``: the verdict of a run file (read back in bounded memory) or of an
MCAP recording, with the same ``status`` as ``squeal simulate``."""
from __future__ import annotations

from pathlib import Path

from .common import model_of, print_summary
from .simulate import RUN_SUFFIXES


def add_parser(subparsers) -> None:
    """The ``analyze`` subcommand and its options."""
    p = subparsers.add_parser('analyze', help='squeal verdict of a run file or an MCAP recording')
    p.add_argument('path', help='run.h5 from simulate --out (or an older run.npz), or a '
                   'rosbag2 MCAP recording (its directory or an .mcap file)')
    p.add_argument('--topic', default=None,
                   help='velocity topic of a recording (default: the first contact_velocity); '
                   'a run file holds one velocity and takes no --topic')
    p.add_argument('--params-file', action='append', default=[], metavar='F',
                   help='params file(s) of the run, for the modal set of a recording')
    p.add_argument('-p', '--param', action='append', default=[], metavar='NAME:=VALUE')
    p.add_argument('--progress', action='store_true',
                   help='progress as log lines on stderr, one every 10 s (the bar is drawn '
                   'only on a terminal)')
    p.add_argument('--json', action='store_true')


_TOPIC_KINDS = {
    'contact_velocity': None, 'observer_velocity': None,
    'friction_force': 'a force [N] (the friction force at the contact)',
    'feedback_force': 'a force [N] (the built-in feedback)',
    'control_force_block': 'a force [N] (control input blocks)',
    'control_force': 'a force [N] (scalar control input)',
    'friction_spectrum': 'a spectrum (the spectrum node\'s output)',
    'spectrum': 'a spectrum (the spectrum node\'s output)',
    'third_octave_bands': 'one-third-octave band levels [dB]',
    'squealing': 'the spectrum node\'s squeal flag (std_msgs/Bool)',
    'squeal_mode': 'the spectrum node\'s detected mode (std_msgs/Int32MultiArray)',
    'squeal_frequency': 'a frequency [Hz] (the spectrum node\'s output)',
    'squeal_level': 'a level [dB] (the spectrum node\'s output)',
    'sound_pressure': 'the sound pressure [Pa] at the receiver (blocks; its dB(A) is the '
                      'spectrum node\'s sound_level_a)',
    'sound_level_a': 'an A-weighted level [dB(A)] (the spectrum node\'s output)',
    'crabbing_speed': 'the crabbing speed V [m/s] (scalar input)',
    'rolling_speed': 'the rolling speed U [m/s] (the route node\'s output)',
    'route_state': 'the route node\'s state [t, position, curvature, U, psi, V, creepage]',
    'controller_status': 'the controller\'s status text',
    'clock': 'the simulation clock', 'diagnostics': 'diagnostics',
}


#: what ``analyze`` reads, for the refusal of anything else
ALLOWED_INPUTS = ('a run file (.h5 or .hdf5 from squeal simulate --out, or an older .npz) '
                  'or a rosbag2 MCAP recording (its directory or an .mcap file in it)')


def input_kind(path: Path) -> str:
    """'run' (HDF5 run file), 'npz' or 'bag' (a directory or an .mcap file); anything
    else, and a path that does not exist, is refused in one line."""
    if not path.exists():
        raise ValueError(f'{path}: no such file or directory; allowed: {ALLOWED_INPUTS}')
    suffix = path.suffix.lower()
    if path.is_file() and suffix in RUN_SUFFIXES:
        return 'run'
    if path.is_file() and suffix == '.npz':
        return 'npz'
    if path.is_dir() or suffix == '.mcap':
        return 'bag'
    raise ValueError(f'{path}: not a run file or recording; allowed: {ALLOWED_INPUTS}')


def refuse_run_file_topic(path: Path, topic: str) -> None:
    """Refuse ``--topic`` for a run file: it holds one velocity stream, not topics."""
    raise ValueError(f'--topic {topic}: {path.name} is a run file, which holds one contact '
                     'velocity and no topics; allowed for run files: no --topic (it picks '
                     'the velocity topic of a recording: a bag directory or an .mcap file)')


def check_topic(path, topic: str) -> None:
    """Refuse a topic of a recording that is no velocity stream, saying what it is."""
    name = topic.rstrip('/').rsplit('/', 1)[-1]
    if name in _TOPIC_KINDS and _TOPIC_KINDS[name] is None:
        return
    try:
        from squeal_ros.io.recording import bag_summary
        topics = sorted(bag_summary(path))
    except Exception:                 # noqa: BLE001 - not a bag: read_run says so
        return
    velocity = [t for t in topics if t.rstrip('/').rsplit('/', 1)[-1]
                in ('contact_velocity', 'observer_velocity')]
    what = _TOPIC_KINDS.get(name)
    if what is None:
        found = any(t.rstrip('/').endswith(topic.rstrip('/')) for t in topics)
        what = ('no squeal_ros velocity stream' if found else
                f'not in this recording (topics: {", ".join(topics)})')
    raise ValueError(f'--topic {topic}: {what}; analyze judges a velocity: allowed: '
                     f'{", ".join(velocity) or "a contact_velocity topic"}')


def run(args) -> int:
    """Verdict of a run file (.h5, streamed), an old .npz, or a recording."""
    from squeal_ros.analysis.verdict import silence
    from squeal_ros.io.progress import Progress
    p = Path(args.path)
    kind = input_kind(p)
    if args.topic is not None and kind != 'bag':
        refuse_run_file_topic(p, args.topic)
    progress = Progress(f'reading {p.name}', log=getattr(args, 'progress', False))
    if kind == 'run':
        try:
            summary = analyze_run_file(p, modes=None, progress=progress)
        finally:
            progress.close()
        print_summary(silence(summary), args.json)
        return 0
    if args.topic is not None:
        check_topic(p, args.topic)
    from squeal_ros.analysis.stream import run_status
    from squeal_ros.analysis.verdict import analyze_run
    from squeal_ros.io.recording import longest_contiguous, read_run
    try:
        t, velocity, friction_force, modes = read_run(p, topic=args.topic, progress=progress)
        progress(1.0)
    finally:
        progress.close()
    if modes is None and (args.params_file or args.param):
        modes = model_of(args).modes
    part, gaps = longest_contiguous(t)       # a recording may have dropped blocks
    t, velocity = t[part], velocity[part]
    friction_force = friction_force[part] if friction_force is not None else None
    summary = analyze_run(t, velocity, friction_force, modes=modes).to_dict()
    summary['gaps'] = gaps
    summary['analysed_s'] = [float(t[0]), float(t[-1])] if len(t) else None
    summary['dominant_frequency_hz'] = summary.get('frequency_hz')
    divergences = 0
    if kind == 'npz':
        import numpy as np
        with np.load(p) as data:
            if 'divergences' in data:
                divergences = int(np.size(data['divergences']))
    summary['divergences'] = divergences
    summary['status'], summary['status_reason'] = run_status(summary, divergences)
    if summary['status'] in ('diverged', 'too short'):
        summary['squeal'] = False
    print_summary(silence(summary), args.json)
    return 0


def analyze_run_file(path, modes=None, chunk: int = 1 << 20, progress=None) -> dict:
    """The verdict of an HDF5 run file, read chunk by chunk (bounded memory);
    ``progress`` is called with the fraction read after each chunk."""
    from squeal_ros.analysis.stream import StreamAnalyzer, run_status
    from squeal_ros.io.runfile import open_run
    with open_run(path) as run:
        analyzer = StreamAnalyzer(run.time_step, modes or run.modes, t0=run.t0)
        for _, v, F in run.iter_chunks(chunk):
            analyzer.feed(v, F)
            if progress is not None:
                progress(analyzer.samples / max(1, run.samples))
        summary = analyzer.summary()
        summary['samples'] = run.samples
        summary['duration_s'] = run.duration
        kept = run.divergences[run.divergences <= run.samples]
        summary['divergences'] = int(kept.size)
        summary['first_divergence_s'] = (float(run.t0 + kept[0] * run.time_step)
                                         if kept.size else None)
        summary['file_status'] = run.status
        if run.status == 'running':
            summary['file_note'] = ('the writer did not close the file (killed?); read up to '
                                    'its last flushed block')
    summary['status'], summary['status_reason'] = run_status(summary, summary['divergences'])
    if summary['status'] in ('diverged', 'too short'):
        summary['squeal'] = False
    return summary

