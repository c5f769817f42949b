"""Parameters of the ``spectrum`` node (group 'spectrum'), added to the one schema.

Importing this module registers the specs with :func:`squeal_ros.params.register`,
so params files and ``-p NAME:=VALUE`` may carry them (``spectrum:`` section or
``/**``).  The spectrum node also declares every model parameter, the wheel's
``vehicle.file`` and ``diagnostics_period``, so one params file (``--params-file
config/wheel.yaml``) gives both nodes the same model: the modes and their growth rates
(:mod:`squeal_ros.live.wheel_judge`); a change of those in :data:`MODAL_PREFIXES` is
checked by building the modal set.

Cross-parameter rules (checked by the node, refused with a one-line reason):

* ``segment_duration`` <= ``window_duration`` (a window holds at least one
  Welch segment);
* ``fmin`` < ``fmax``; ``fmax`` above what the stream's sample rate allows is
  clipped at run time to (fs/2) / 10^0.1 (so the peak's one-third-octave band
  lies inside the spectrum) and the clipping is logged and shown in diagnostics;
* ``detector.off_prominence`` <= ``detector.on_prominence`` (hysteresis).
"""
from __future__ import annotations

from .schema import BOOL, DOUBLE, STRING, Spec, register
from squeal_ros.thresholds import MIN_LEVEL_DB, OFF_PROMINENCE_DB, ON_PROMINENCE_DB

#: Welch windows offered (any :func:`scipy.signal.get_window` name would do; these
#: are the ones whose properties are documented in docs/nodes/spectrum.md).
WELCH_WINDOWS = ('hann', 'hamming', 'blackman', 'blackmanharris', 'flattop', 'boxcar')

#: Model parameters (group 'model') that determine the modal set; the spectrum
#: node declares every spec whose name starts with one of these.
MODAL_PREFIXES = ('disc.', 'modes.', 'contact.', 'observers.')

SPECTRUM_SPECS = (
    Spec('window_duration', DOUBLE, 0.1, 's',
         'Length of the sliding analysis window of contact_velocity (and friction_force); '
         'consecutive windows overlap by 1 - 1/(publish_rate window_duration) when that is '
         'positive.', low=0.0, low_open=True, high=10.0, group='spectrum'),
    Spec('publish_rate', DOUBLE, 10.0, 'Hz',
         'Analyses (and publications) per second of simulation time, i.e. of the sample '
         'times carried by the blocks.', low=0.0, low_open=True, high=1000.0,
         group='spectrum'),
    Spec('segment_duration', DOUBLE, 0.02, 's',
         'Welch segment length; bin spacing about 1/segment_duration (50 Hz for 0.02 s). '
         'Must not exceed window_duration.', low=0.0, low_open=True, high=10.0,
         group='spectrum'),
    Spec('segment_overlap', DOUBLE, 0.5, '',
         'Fraction of a Welch segment shared with the next one.', low=0.0, high=1.0,
         high_open=True, group='spectrum'),
    Spec('welch_window', STRING, 'hann', '',
         'Window applied to each Welch segment (scipy.signal.get_window name; periodic).',
         choices=WELCH_WINDOWS, group='spectrum'),
    Spec('fmin', DOUBLE, 100.0, 'Hz',
         'Lowest frequency of the peak search, the published spectra and the '
         'one-third-octave bands (the band containing fmin is the first).', low=0.0,
         low_open=True, high=1e6, group='spectrum'),
    Spec('fmax', DOUBLE, 20000.0, 'Hz',
         'Highest frequency of the peak search, spectra and bands; clipped to '
         '(fs/2)/10^0.1 of the stream when above.', low=0.0, low_open=True, high=1e7,
         group='spectrum'),
    Spec('detector.on_prominence', DOUBLE, ON_PROMINENCE_DB, 'dB',
         'One-third-octave tonal prominence (band level minus the mean of its two neighbours; '
         'ISO 1996-2 Annex K uses the margin over both) at or above which a window counts '
         'towards squealing.', low=-100.0,
         high=200.0, group='spectrum'),
    Spec('detector.off_prominence', DOUBLE, OFF_PROMINENCE_DB, 'dB',
         'Prominence below which a window counts towards not squealing '
         '(<= detector.on_prominence).', low=-100.0, high=200.0, group='spectrum'),
    Spec('detector.min_level', DOUBLE, MIN_LEVEL_DB, 'dB re 1e-9 m/s',
         'Overall window velocity level below which a window is quiet whatever its '
         'prominence.', low=-300.0, high=300.0, group='spectrum'),
    Spec('detector.on_hold', DOUBLE, 0.0, 's',
         'Simulation time windows must stay loud and tonal before squealing turns true '
         '(0 = the first such window; each window already spans window_duration).',
         low=0.0, high=60.0, group='spectrum'),
    Spec('detector.off_hold', DOUBLE, 0.1, 's',
         'Simulation time windows must stay quiet or non-tonal before squealing turns '
         'false.', low=0.0, high=60.0, group='spectrum'),
    Spec('mode_tolerance', DOUBLE, 0.05, '',
         'Largest distance between the peak and a free frequency f_mn, as a fraction of '
         'f_mn, at which the peak is assigned to disc mode (m, n).', low=0.0, low_open=True,
         high=1.0, group='spectrum'),
    Spec('wheel_node', STRING, '', '',
         "Node whose modal parameters (disc.*, modes.*, contact.*, observers.*) are read "
         "through its parameter service, e.g. 'wheel' (relative to this node's namespace); "
         "'' = use this node's own parameters (same params file as the wheel).",
         group='spectrum'),
    Spec('max_analysis_rate', DOUBLE, 50.0, 'Hz',
         'Upper limit of analyses per steady-clock second (a wheel running faster than real '
         'time would otherwise cost publish_rate times its speed-up); due windows beyond it '
         'are skipped and counted.  0 = no limit.', low=0.0, high=10000.0,
         group='spectrum'),
    Spec('stream_thread', BOOL, True, '',
         'Take blocks in a dedicated thread with its own wait set (less than half the CPU '
         'of executor callbacks at 200 blocks/s); false = ordinary executor callbacks.',
         read_only=True, group='spectrum'),
)

register(*SPECTRUM_SPECS)
