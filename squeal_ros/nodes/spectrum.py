"""The ``spectrum`` node: spectra, one-third-octave bands and squeal verdicts of a wheel.

A thin adapter around :mod:`squeal_ros.analysis` (the same code as ``squeal
analyze``): it keeps a sliding window of the streamed blocks, runs
:func:`~squeal_ros.analysis.analyze_frame` on it at ``publish_rate`` and
publishes what the analysis finds.  No spectral estimation lives here.

Topics, array layouts, the analysis, the modal set, the stream thread and the QoS are
described in ``docs/nodes.md`` (the spectrum node); windowing, gaps and bad blocks in
:mod:`squeal_ros.live.spectrum_stream`; the QoS profiles are :mod:`squeal_ros.nodes.qos`.
"""
from __future__ import annotations

import collections
import math
import sys
import threading
import time
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.node import Node
from std_msgs.msg import (Bool, Float64, Float64MultiArray, Int32MultiArray,
                          MultiArrayDimension)

from squeal_ros.analysis import SquealDetector, analyze_frame
from squeal_ros.model.system import ModalSet
from squeal_ros.params import ParameterError
from .blocks import BlockError, make_rows, read_block
from squeal_ros.live.spectrum_stream import (  # noqa: F401
    FRAME_HISTORY, INVALID_KINDS, OTHER_KINDS, RESET_KINDS, STREAMS, Frame, Settings,
    StreamState, check_settings, floor_levels, modal_names, modal_set_from, node_specs)
from squeal_ros.live.spectrum_report import (check_update, diagnostics, friction_rows,
                                             new_period, sound_level_a, stream_counts,
                                             velocity_window)
from squeal_ros.live.wheel_judge import (Judge, change_lines, given_judge, judge_from,
                                         judged_names, mode_text)
from .entry import spin_node
from .modes_client import ModesFromNode
from .publisher_watch import PublisherWatch
from .qos import BLOCK_QOS, OUTPUT_QOS
from .reporting import ThrottledLog
from .take_thread import NeverExecuted, TakeThread
from .ros_params import declare_specs, watch_specs

OUT_QOS = OUTPUT_QOS

#: shortest steady time between two wake-ups of the stream thread [s]: it then takes
#: all queued blocks at once (2 per topic at real time), fewer wake-ups; far below
#: the 1 s of blocks the KEEP_LAST 100 queue holds
STREAM_BATCH_PERIOD = 0.02


class SpectrumNode(Node):
    """Sliding-window spectra and squeal verdicts of a block stream (module docstring).

    Parameters
    ----------
    node_name : ROS node name (default ``spectrum``).
    autostart : start the stream thread at once (``stream_thread`` true); with
        False call :meth:`start`.
    **kwargs : passed to :class:`rclpy.node.Node` (``context``,
        ``parameter_overrides``, ``cli_args``, ``namespace``, ...).

    Raises
    ------
    ParameterError
        When the initial parameters (overrides, params files) are invalid.
    """

    def __init__(self, node_name: str = 'spectrum', *, autostart: bool = True, **kwargs):
        super().__init__(node_name, **kwargs)
        self._take: TakeThread | None = None
        self._started = False
        specs = node_specs()
        try:
            self._values = declare_specs(self, specs)
            reason = check_settings(self._values)
            if reason:
                name, _, text = reason.partition(': ')
                raise ParameterError(name, text)
            if self._values['wheel_node']:
                try:
                    self.resolve_service_name(f'{self._values["wheel_node"]}/get_parameters')
                except Exception as err:
                    raise ParameterError('wheel_node', f'{self._values["wheel_node"]!r} is not '
                                         f'a valid node name ({err})') from None
            judge = judge_from(self._values)
        except ParameterError:
            super().destroy_node()
            raise
        self._lock = threading.Lock()
        self._settings = Settings.from_values(self._values)
        self._applied = self._settings
        self._judge, self._modes_source = judge, 'own parameters'
        self._streams = {name: StreamState(name, self._settings) for name in STREAMS}
        s = self._settings
        self._detector = SquealDetector(s.on_prominence, s.off_prominence, s.min_level,
                                        s.on_hold, s.off_hold)
        self._counts = {k: 0 for k in OTHER_KINDS}
        self._log = ThrottledLog(self.get_logger)
        self._frames: collections.deque[Frame] = collections.deque(maxlen=FRAME_HISTORY)
        self._period = new_period({})
        self._fmax_used = math.nan
        self._fmax_note: tuple[float, float] | None = None
        # outputs
        self._pub_spec = self.create_publisher(Float64MultiArray, 'spectrum', OUT_QOS)
        self._pub_fspec = self.create_publisher(Float64MultiArray, 'friction_spectrum', OUT_QOS)
        self._pub_bands = self.create_publisher(Float64MultiArray, 'third_octave_bands', OUT_QOS)
        self._pub_freq = self.create_publisher(Float64, 'squeal_frequency', OUT_QOS)
        self._pub_level = self.create_publisher(Float64, 'squeal_level', OUT_QOS)
        self._pub_squeal = self.create_publisher(Bool, 'squealing', OUT_QOS)
        self._pub_mode = self.create_publisher(Int32MultiArray, 'squeal_mode', OUT_QOS)
        self._pub_la = self.create_publisher(Float64, 'sound_level_a', OUT_QOS)
        self._pub_diag = self.create_publisher(DiagnosticArray, '/diagnostics', OUTPUT_QOS)
        # inputs
        self._threaded = bool(self._values['stream_thread'])
        group = NeverExecuted() if self._threaded else None
        self._subs = {name: self.create_subscription(
            Float64MultiArray, name, self._callback_for(name), BLOCK_QOS, callback_group=group)
            for name in STREAMS}
        if self._threaded:
            self._take = TakeThread(
                self, [(self._subs[name], self._batch_handler(name)) for name in STREAMS],
                group=group, on_error=self._internal_error, batch_period=STREAM_BATCH_PERIOD,
                name=f'{self.get_name()}-stream')
        self._watch_v = PublisherWatch(
            self, 'contact_velocity', 'blocks of several wheels interleave here and the window '
            'restarts at each time jump; give each wheel its own namespace', own=0)
        # modal set from another node
        self._mclient: ModesFromNode | None = None
        self._setup_modes_client(self._values['wheel_node'])
        self._diag_timer = self.create_timer(self._values['diagnostics_period'],
                                             self._publish_diagnostics)
        watch_specs(self, specs, self._accept)
        self.context.on_shutdown(self._on_context_shutdown)
        self.get_logger().info(
            f'window {s.window_duration:g} s every {s.hop:g} s of stream time, Welch segments '
            f'{s.segment_duration:g} s ({s.welch_window}, overlap {s.segment_overlap:g}), '
            f'{s.fmin:g}-{s.fmax:g} Hz; modes {mode_text(judge.modes)} ({self._modes_source}); '
            f'{judge.rule}; blocks taken by {"a stream" if self._threaded else "the executor"}'
            f'{" thread" if self._threaded else ""}')
        if autostart:
            self.start()

    # ------------------------------------------------------------------ life cycle
    def start(self) -> None:
        """Start the stream thread (no-op with ``stream_thread`` false or when running)."""
        if self._take is None or self._started:
            return
        self._started = True
        self._take.start()

    def stop(self) -> None:
        """Stop the stream thread and wait for it."""
        take = getattr(self, '_take', None)
        if take is not None:
            take.stop()

    def destroy_node(self):
        self.stop()
        return super().destroy_node()

    def _on_context_shutdown(self) -> None:
        if self._take is not None:
            self._take.request_stop()

    # ------------------------------------------------------------------ accessors
    @property
    def stream_thread_alive(self) -> bool:
        """True while the stream thread takes blocks (False with ``stream_thread`` off)."""
        return self._take is not None and self._take.is_alive()

    @property
    def modes(self) -> ModalSet:
        """The modal set the peak is matched against."""
        with self._lock:
            return self._judge.modes

    judge = property(lambda self: self._judge, doc='The modes and growth rates a falling '
                     'tone is judged by (:class:`~squeal_ros.live.wheel_judge.Judge`).')

    @property
    def modes_source(self) -> str:
        """Where the modal set came from ('own parameters' or 'node /name')."""
        with self._lock:
            return self._modes_source

    @property
    def squealing(self) -> bool:
        """The current verdict."""
        with self._lock:
            return self._detector.squealing

    def frames(self) -> list[Frame]:
        """The most recent analyses of the velocity window, oldest first."""
        with self._lock:
            return list(self._frames)

    def counts(self) -> dict[str, int]:
        """Problem and reset counts by kind ('contact_velocity.gap', 'analysis_error', ...)."""
        with self._lock:
            return stream_counts(self._counts, self._streams)

    # ------------------------------------------------------------------ reporting
    def _report(self, kind: str, detail: str, level: str = 'warning') -> None:
        """Log one problem, at most once per LOG_THROTTLE s per kind (caller counts)."""
        self._log(kind, detail, level)

    def _count(self, kind: str, detail: str, level: str = 'warning') -> None:
        """Count a problem of OTHER_KINDS and log it (throttled); caller holds the lock."""
        self._counts[kind] = self._counts.get(kind, 0) + 1
        self._report(kind, f'{detail} ({self._counts[kind]} so far)', level)

    # ------------------------------------------------------------------ parameters
    def _accept(self, updates: dict[str, Any]) -> str | None:
        """Validate a parameter change (executor thread); hand it to the stream."""
        reason, merged, _ = check_update(self._values, updates)
        if reason:
            return reason
        if 'wheel_node' in updates and updates['wheel_node'] != self._values['wheel_node']:
            try:
                self._setup_modes_client(updates['wheel_node'])
            except Exception as err:
                return f'wheel_node: {updates["wheel_node"]!r} is not a valid node name ({err})'
        self._values = merged
        with self._lock:
            self._settings = Settings.from_values(merged)
        if not merged['wheel_node'] and ('wheel_node' in updates
                                         or any(k in updates for k in judged_names())):
            self._use_judge(judge_from(merged, self._judge), 'own parameters')
        if 'diagnostics_period' in updates:
            self.destroy_timer(self._diag_timer)
            self._diag_timer = self.create_timer(merged['diagnostics_period'],
                                                 self._publish_diagnostics)
        return None

    def _apply_settings(self) -> None:
        """Bring windows and detector to the settings in force (stream side, lock held)."""
        s = self._settings
        if s is self._applied:
            return
        for st in self._streams.values():
            st.window.configure(s.window_duration, s.hop)
        d = self._detector
        d.on_threshold_db, d.off_threshold_db = s.on_prominence, s.off_prominence
        d.min_level_db, d.on_hold_s, d.off_hold_s = s.min_level, s.on_hold, s.off_hold
        self._applied = s

    # ------------------------------------------------------------------ modal set via service
    def _setup_modes_client(self, name: str) -> None:
        """Read the modal set from node ``name`` ('' = own parameters); raises if invalid."""
        client = None if not name else ModesFromNode(
            self, name, lambda j, n: self._use_judge(j, f'node {n}'), self._on_modes_problem,
            lambda values: judge_from(values, self._judge))
        if self._mclient is not None:
            self._mclient.destroy()
        self._mclient = client
        if client is not None:
            with self._lock:
                self._modes_source = f'own parameters (waiting for {client.node_name})'

    def use_modes(self, modes: ModalSet, source: str, model=None) -> None:
        """Name tones by ``modes`` (from ``source``), their decay by ``model``'s δ (None: 1 dB)."""
        self._use_judge(given_judge(modes, model), source)

    def _use_judge(self, judge: Judge, source: str) -> None:
        with self._lock:
            old, self._judge, self._modes_source = self._judge, judge, source
        for line in change_lines(old, judge, source):
            self.get_logger().info(line)

    def _on_modes_problem(self, kind: str, detail: str, level: str = 'warning') -> None:
        with self._lock:
            self._count(kind, detail, level)

    # ------------------------------------------------------------------ input
    def _callback_for(self, name: str):
        def callback(msg: Float64MultiArray) -> None:
            try:
                self._on_block(name, msg)
            except Exception as err:  # never let the stream die
                with self._lock:
                    self._count('internal_error', f'{type(err).__name__}: {err}', 'error')
        return callback

    def _batch_handler(self, name: str):
        """Handler of the messages the stream thread took from one subscription."""
        callback = self._callback_for(name)

        def handle(msgs: list[Float64MultiArray]) -> None:
            for msg in msgs:
                callback(msg)
        return handle

    def _internal_error(self, err: BaseException) -> None:
        with self._lock:
            self._count('internal_error', f'{type(err).__name__}: {err}', 'error')

    def _on_block(self, name: str, msg: Float64MultiArray) -> None:
        """One block of one stream: checks, window, the analysis when due; then counted."""
        try:
            self._handle_block(name, msg)
        finally:
            with self._lock:
                self._streams[name].taken += 1

    def _handle_block(self, name: str, msg: Float64MultiArray) -> None:
        wall = time.monotonic()
        with self._lock:
            self._apply_settings()
            st = self._streams[name]
            st.last_block_wall = wall
            try:
                t, x = read_block(msg)
                events = st.window.push(t, x)
                st.blocks += 1
                st.samples += int(t.size)
            except BlockError as err:
                st.counts[err.kind] = st.counts.get(err.kind, 0) + 1
                self._report(f'{name}.{err.kind}', f'block refused: {err} '
                             f'({st.counts[err.kind]} so far)')
                return
            for kind, text in events:
                st.counts[kind] += 1
                self._report(f'{name}.{kind}', f'{text} ({st.counts[kind]} so far)')
                if kind == 'time_jump_back' and name == 'contact_velocity':
                    self._detector.reset()
            if not st.window.due():
                return
            w = st.window
            w.advance()
            s = self._settings
            if s.max_analysis_rate > 0 and wall - st.last_analysis_wall < 1.0 / s.max_analysis_rate:
                st.skipped += 1
                return
            st.last_analysis_wall = wall
            job = (w.data(), w.dt, w.t_start, w.t_last, s, self._judge)
        if name == 'contact_velocity':
            self._analyse_velocity(*job)
        elif name == 'sound_pressure':
            self._analyse_sound(*job)
        else:
            self._analyse_friction(*job)

    # ------------------------------------------------------------------ analysis
    def _locked_fmax(self, f_top: float, s: Settings) -> float:
        """fmax clipped as analyze_frame clips it (the peak's band inside the spectrum)."""
        limit = f_top / 10 ** 0.1
        with self._lock:
            if s.fmax > limit and self._fmax_note != (s.fmax, limit):
                self._fmax_note = (s.fmax, limit)
                self._count('fmax_clipped', f'fmax {s.fmax:g} Hz is above what the sample '
                            f'rate allows; using {limit:.6g} Hz (Nyquist {f_top:.6g} Hz / '
                            '10^0.1)', 'info')
        return min(s.fmax, limit)

    def _analyse_velocity(self, x, dt, t_start, t_end, s: Settings, judge: Judge) -> None:
        c0 = time.perf_counter()
        fs = 1.0 / dt
        try:
            frame = analyze_frame(x, fs, segment_duration=s.segment_duration,
                                  overlap=s.segment_overlap, window=s.welch_window,
                                  fmin=s.fmin, fmax=s.fmax)
        except ValueError as err:
            with self._lock:
                self._count('analysis_error', f'window ending at t = {t_end:.9g} s not '
                            f'analysed: {err}')
            return
        fmax = self._locked_fmax(float(frame.f[-1]), s)
        out = velocity_window(frame, t_end, s, judge.modes, self._detector, fmax, judge)
        freq, tone, mode, squealing = out.frequency_hz, out.tone_level_db, out.mode, out.squealing
        self._pub_spec.publish(make_rows(out.spectrum, 'bin'))
        self._pub_bands.publish(make_rows(out.bands, 'band'))
        self._pub_freq.publish(Float64(data=freq))
        self._pub_level.publish(Float64(data=tone))
        self._pub_squeal.publish(Bool(data=bool(squealing)))
        mode_msg = Int32MultiArray(data=list(mode) if mode is not None else [-1, -1])
        mode_msg.layout.dim = [MultiArrayDimension(label='m_n', size=2, stride=2)]
        self._pub_mode.publish(mode_msg)
        if squealing != out.was_squealing:
            where = f'{freq:.1f} Hz, mode {mode}, {tone:.1f} dB re 1e-9 m/s, prominence ' \
                f'{frame.prominence_db:.1f} dB'
            self.get_logger().info(f'squeal {"on" if squealing else "off"} at t = '
                                   f'{t_end:.6g} s ({where})')
        elapsed = time.perf_counter() - c0
        with self._lock:
            self._fmax_used = fmax
            self._frames.append(Frame(t_start, t_end, freq, tone, float(frame.level_db),
                                      float(frame.prominence_db), bool(squealing), mode, fmax,
                                      float(frame.level_change_db)))
            self._streams['contact_velocity'].analyses += 1
            p = self._period
            p['n'] += 1
            p['sum'] += elapsed
            p['max'] = max(p['max'], elapsed)

    def _analyse_friction(self, x, dt, t_start, t_end, s: Settings, judge: Judge) -> None:
        c0 = time.perf_counter()
        try:
            rows = friction_rows(x, dt, s, lambda f_top: self._locked_fmax(f_top, s))
        except ValueError as err:
            with self._lock:
                self._count('analysis_error', f'friction window ending at t = {t_end:.9g} s '
                            f'not analysed: {err}')
            return
        self._pub_fspec.publish(make_rows(rows, 'bin'))
        elapsed = time.perf_counter() - c0
        with self._lock:
            self._streams['friction_force'].analyses += 1
            p = self._period
            p['fn'] += 1
            p['fsum'] += elapsed

    def _analyse_sound(self, x, dt, t_start, t_end, s: Settings, judge: Judge) -> None:
        """A-weighted level (IEC 61672-1) of the window's sound pressure, all frequencies."""
        try:
            level = sound_level_a(x, dt, s)
        except ValueError as err:
            with self._lock:
                self._count('analysis_error', f'sound window ending at t = {t_end:.9g} s '
                            f'not analysed: {err}')
            return
        self._pub_la.publish(Float64(data=level))
        with self._lock:
            self._streams['sound_pressure'].analyses += 1

    # ------------------------------------------------------------------ diagnostics
    def diagnostics_status(self) -> DiagnosticStatus:
        """The current DiagnosticStatus (also published on /diagnostics); starts a new period."""
        counts = self.counts()
        with self._lock:
            kind, message, values = diagnostics(
                counts, self._period, self._streams, self._frames, self._detector.squealing,
                self._fmax_used, self._modes_source, self._judge, self._threaded)
            self._period = new_period(counts)
            self._period['blocks'] = {name: self._streams[name].blocks for name in STREAMS}
        level = {'stale': DiagnosticStatus.STALE, 'warn': DiagnosticStatus.WARN,
                 'ok': DiagnosticStatus.OK}[kind]
        return DiagnosticStatus(level=level, name=self.get_fully_qualified_name(),
                                message=message, hardware_id='squeal_ros spectrum',
                                values=[KeyValue(key=k, value=v) for k, v in values])

    def _publish_diagnostics(self) -> None:
        self._watch_v.check()
        msg = DiagnosticArray(status=[self.diagnostics_status()])
        msg.header.stamp = self.get_clock().now().to_msg()
        self._pub_diag.publish(msg)


def main(args: list[str] | None = None) -> int:
    """Entry point of ``spectrum`` (``ros2 run squeal_ros spectrum``, ``squeal spectrum``).

    args: full argv.
    """
    return spin_node(SpectrumNode, 'spectrum', args)


if __name__ == '__main__':
    sys.exit(main(sys.argv))
