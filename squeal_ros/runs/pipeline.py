"""The offline run pipeline: the iteration in chunks, each chunk to the analysis and sinks.

:func:`stream_run` is the one loop.  Each chunk of
:class:`~squeal_ros.model.iteration.Simulator` goes to a
:class:`~squeal_ros.analysis.stream.StreamAnalyzer` and, when asked, to a run file
(:class:`~squeal_ros.io.runfile.RunWriter`) and other sinks (sound, WAV, plot
digest, route timeline), then is dropped: memory stays bounded whatever the
duration.  Under a route, the chunks are the wheel's blocks and V (and U) are held
over each (:func:`route_block`), as the wheel holds the route node's messages.

:func:`simulate_run` assembles the sinks of ``squeal simulate`` (and, with no
outputs, of a sweep's simulate case) around it; :func:`simulate_route` keeps every
block of a route run (what the tests compare).

Ctrl-C (SIGINT) is taken between chunks: the run stops, the file is closed
with what was simulated (status 'interrupted'), and the outcome says so.
"""
from __future__ import annotations

import signal
import threading
from dataclasses import dataclass, field
from typing import Any
from collections.abc import Callable

from ..analysis.stream import StreamAnalyzer, run_status
from ..model.chunks import CHUNK



def route_chunk(time_step: float, block_duration: float | None = None) -> int:
    """Samples per route hold: the wheel's block, ``block_duration`` [s] (default: the
    wheel's own default, params/wheel.py: 10 ms, 1667 samples at Δt = 6 µs)."""
    if block_duration is None:
        from ..params import SPEC_BY_NAME, defaults
        defaults('wheel')                  # registers the wheel's specs
        block_duration = SPEC_BY_NAME['block_duration'].default
    return max(1, int(round(block_duration / time_step)))


@dataclass
class RunOutcome:
    """How a streamed run ended and what it found."""

    samples: int
    requested_samples: int
    time_step: float
    divergences: int = 0
    first_divergence_s: float | None = None
    stopped: bool = False            # divergence_policy: stop ended it
    interrupted: bool = False        # Ctrl-C ended it
    summary: dict = field(default_factory=dict)

    @property
    def duration(self) -> float:
        return self.samples * self.time_step


class _SigintFlag:
    """Turn SIGINT into a flag polled between chunks (main thread only)."""

    def __init__(self):
        self.hit = False
        self._old = None

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            self._old = signal.signal(signal.SIGINT, self._handler)
        return self

    def _handler(self, signum, frame):
        if self.hit:                    # a second Ctrl-C: the user insists
            raise KeyboardInterrupt
        self.hit = True

    def __exit__(self, *exc):
        if self._old is not None:
            signal.signal(signal.SIGINT, self._old)


def stream_run(model: Any, samples: int, *, kernel: str = 'fast', chunk: int = CHUNK,
               writer: Any = None, sinks: tuple = (), analyzer: StreamAnalyzer | None = None,
               progress: Callable[[float], None] | None = None, route: Any = None,
               route_samples: int | None = None, judge: bool = True) -> RunOutcome:
    """Run ``model`` from rest for ``samples`` samples, streaming each chunk.

    Parameters
    ----------
    model : the validated model.
    samples : samples to simulate (the run may stop earlier: divergence_policy
        'stop', or Ctrl-C).
    writer : a :class:`~squeal_ros.io.runfile.RunWriter`, or None.
    sinks : further objects with ``append(block)`` (e.g. a WAV stream).
    analyzer : the analysis accumulator (one is made when None).
    progress : called with the fraction done after each chunk.
    route : a :class:`~squeal_ros.model.route.Route`: V (and U of the creep_curve and polach
        laws, and polach's s_x) is taken at the start of each chunk of ``route_samples`` samples
        (the wheel's block, :func:`route_chunk`) and held, as the wheel does with the route
        node's messages.
    judge : False: no analysis (``summary`` empty), for a caller that keeps the blocks.

    Returns the :class:`RunOutcome` with ``summary``: the verdict as a dict with
    ``status`` and ``status_reason`` (:func:`~squeal_ros.analysis.stream.run_status`),
    ``divergences``, ``samples`` and ``duration_s``.  The writer is closed with the
    status and verdict.
    """
    from ..model.iteration import Simulator
    sim = Simulator(model, kernel)
    if judge:
        analyzer = analyzer or run_analyzer(model)
    if route is not None and route_samples is None:
        route_samples = route_chunk(model.time_step)
    out = RunOutcome(0, int(samples), model.time_step)
    status = 'complete'
    try:
        with _SigintFlag() as sigint:
            while sim.sample < samples:
                if route is None:
                    blk = sim.advance(min(chunk, samples - sim.sample))
                else:
                    blk = route_block(sim, route, min(route_samples, samples - sim.sample))
                if judge:
                    analyzer.feed(blk.velocity, blk.friction_force)
                if writer is not None:
                    writer.append(blk)
                for sink in sinks:
                    sink.append(blk)
                _count_divergences(out, blk, model.time_step)
                if progress is not None:
                    progress(sim.sample / samples)
                if blk.stopped:
                    out.stopped, status = True, 'stopped'
                    break
                if sigint.hit:
                    out.interrupted, status = True, 'interrupted'
                    break
    except BaseException as err:
        if writer is not None:        # what was written stays readable
            writer.close('interrupted' if isinstance(err, KeyboardInterrupt) else 'failed')
        raise
    out.samples = sim.sample
    try:
        out.summary = summarise(analyzer, out) if judge else {}
    finally:                          # the file is closed even if the analysis fails
        if writer is not None:
            writer.close(status, out.summary or None)
    return out


def _count_divergences(out: RunOutcome, blk: Any, time_step: float) -> None:
    """Add the divergences of block ``blk`` to ``out`` (the first one's time once)."""
    if blk.divergences:
        if out.first_divergence_s is None:
            out.first_divergence_s = blk.divergences[0] * time_step
        out.divergences += len(blk.divergences)


def mode_growth_rates(model: Any) -> list[float] | None:
    """The linear growth rate δ [1/s] of each mode at the model's operating point
    (:func:`~squeal_ros.model.stability.mode_stability`), for the verdict's decay test;
    None where the analysis has no answer (a mode that does not pair, a singular law)."""
    from ..model.stability import mode_stability
    try:
        return [ms.growth_rate_per_s for ms in mode_stability(model)]
    except (ArithmeticError, RuntimeError, ValueError):
        return None


def run_analyzer(model: Any) -> StreamAnalyzer:
    """The verdict accumulator of a run of ``model``: its modes name the tone, their
    growth rates tell a stable mode's ring-down from squeal."""
    return StreamAnalyzer(model.time_step, model.modes,
                          mode_growth_rates=mode_growth_rates(model))


#: operating points whose growth rates a route run keeps (a transition gives one per block)
ROUTE_RATES_CACHE = 1024


def route_growth_rates(model: Any, route: Any) -> Callable[[float], tuple]:
    """``rates(t)``: the stability analysis of the operating point a route block starting
    at ``t`` [s] runs under (V, and U and s_x of the creep_curve and polach laws, read as
    :func:`route_block` reads them), for the route timeline's ring-down test
    (:class:`~squeal_ros.analysis.timeline.SquealTimeline`): (:func:`mode_growth_rates`,
    the largest growth rate of any eigenvalue,
    :func:`~squeal_ros.model.stability.max_growth_rate`), each None where the analysis has
    no answer; each point analysed once."""
    import dataclasses
    from functools import lru_cache
    from ..model.route import clock_time, with_rolling_speed
    from ..model.stability import max_growth_rate

    @lru_cache(maxsize=ROUTE_RATES_CACHE)
    def at_point(V: float, U: float, s_x: float) -> tuple:
        point = dataclasses.replace(with_rolling_speed(model, U, s_x), crabbing_speed=V)
        rates = mode_growth_rates(point)
        try:
            largest = float(max_growth_rate(point))
        except (ArithmeticError, RuntimeError, ValueError):
            largest = None
        return (None if rates is None else tuple(rates)), largest

    def rates(t: float) -> tuple:
        st = route.states([clock_time(t)])
        return at_point(float(st['crabbing_speed'][0]), float(st['rolling_speed'][0]),
                        float(st['longitudinal_creepage'][0]))
    return rates


def route_block(sim, route, n: int):
    """One block under a route: V (and U and s_x of the creep_curve and polach laws) at the block
    start's clock time (:func:`~squeal_ros.model.route.clock_time`, as the route node reads the
    wheel's /clock), held over its ``n`` samples."""
    from ..model.route import clock_time, with_rolling_speed
    st = route.states([clock_time(sim.sample * sim.model.time_step)])
    new = with_rolling_speed(sim.model, float(st['rolling_speed'][0]),
                             float(st['longitudinal_creepage'][0]))
    if new is not sim.model:
        sim.set_model(new, keep_state=True)
    return sim.advance(n, crabbing_speed=float(st['crabbing_speed'][0]))


def summarise(analyzer: StreamAnalyzer, out: RunOutcome) -> dict:
    """The verdict dict of a streamed run, with its status."""
    summary = analyzer.summary()        # squeal None for a run stopped after a few samples
    summary['samples'] = int(out.samples)
    summary['duration_s'] = out.samples * out.time_step
    summary['divergences'] = int(out.divergences)
    summary['first_divergence_s'] = out.first_divergence_s
    summary['stopped'] = out.stopped
    summary['interrupted'] = out.interrupted
    summary['status'], summary['status_reason'] = run_status(summary, out.divergences)
    if summary['status'] in ('diverged', 'too short'):
        summary['squeal'] = False
    return summary


@dataclass
class SimulateRun:
    """A :func:`simulate_run`: the outcome, the sound levels and the sinks kept."""

    outcome: RunOutcome
    levels: dict            # run_sound_levels: L_W, L_p, L_A at the receiver, or a note
    analyzer: StreamAnalyzer
    plot_digest: Any = None
    wav: Any = None
    timeline: Any = None


def simulate_run(model: Any, samples: int, *, kernel: str = 'fast', route: Any = None,
                 route_samples: int | None = None, out: str | None = None,
                 store_time: bool = False, plot: bool = False, wav: str | None = None,
                 full_scale: float | None = None, progress: Callable | None = None
                 ) -> SimulateRun:
    """``squeal simulate``'s run: :func:`stream_run` with its sinks.

    Always the sound of the final window (:func:`~.sound_levels.final_window_sink`, the
    levels at the receiver); with ``out`` a run file, ``plot`` a plot digest, ``wav`` a
    48 kHz WAV (velocity normalised to its peak, or the sound pressure with
    ``full_scale`` [Pa] as digital full scale); with ``route`` the squeal timeline.
    A sweep's simulate case is this with no outputs.  Paths are checked by the caller.
    """
    from .sound_levels import final_window_sink, run_sound_levels
    sinks = []
    # per-mode pressures of the final window (sound_replay.py), any integration scheme
    sound = final_window_sink(model, every_block=bool(wav) and full_scale is not None)
    sinks.append(sound)
    digest = wav_stream = timeline = writer = None
    if plot:
        from ..io.stream_plot import PlotDigest
        digest = PlotDigest(samples, model.time_step)
        sinks.append(digest)
    if wav:
        from ..io.wav_stream import WavStream
        wav_stream = WavStream(wav, 1.0 / model.time_step, full_scale=full_scale,
                               signal=sound.pressure if full_scale is not None else None)
        sinks.append(wav_stream)
    if out:
        from ..io.runfile import RunWriter
        writer = RunWriter(out, model, samples, store_time=store_time)
    if route is not None:           # where on the route it squeals (analysis/timeline.py)
        from ..analysis.timeline import SquealTimeline
        timeline = SquealTimeline(model.time_step, model.modes,
                                  growth_rates=route_growth_rates(model, route))
        sinks.append(timeline)
    analyzer = run_analyzer(model)
    try:
        # with a run file, chunks of its chunk length: each write fills whole HDF5 chunks
        from ..io.runfile import chunk_length
        chunk = chunk_length(samples) if writer is not None else CHUNK
        outcome = stream_run(model, samples, kernel=kernel, chunk=chunk, writer=writer,
                             sinks=tuple(sinks), analyzer=analyzer, progress=progress,
                             route=route, route_samples=route_samples)
    finally:
        if wav_stream is not None:
            wav_stream.close()
    return SimulateRun(outcome, run_sound_levels(model, sound, outcome.summary), analyzer,
                       digest, wav_stream, timeline)


def simulate_route(model: Any, route: Any, duration: float, kernel: str = 'fast',
                   chunk_duration: float = 0.01, progress: Callable | None = None):
    """Run ``model`` from rest for ``duration`` s with V(t) (and U(t)) from ``route``,
    every block kept: one :class:`~squeal_ros.model.iteration.Block`.

    The blocks of :func:`stream_run` under ``route``, ``chunk_duration`` (the wheel's
    ``block_duration``) each, V and U held over each.  Deterministic: the same route
    gives the same run bit for bit.
    """
    from ..model.iteration import join_blocks
    kept = _Keep()
    stream_run(model, int(round(duration / model.time_step)), kernel=kernel, sinks=(kept,),
               progress=progress, route=route,
               route_samples=route_chunk(model.time_step, chunk_duration), judge=False)
    if not kept.blocks:
        from ..model.iteration import Simulator
        kept.blocks.append(Simulator(model, kernel).advance(0))
    return join_blocks(kept.blocks)


class _Keep:
    """A sink that keeps every block."""

    def __init__(self):
        self.blocks = []

    def append(self, block) -> None:
        self.blocks.append(block)


def route_model(model: Any, route: Any) -> Any:
    """The model a route runs: its ``route.parameters`` applied on top of ``model``."""
    from ..model.system import build_model
    if route.values == model.params:
        return model
    values = {k: v for k, v in route.values.items() if k in model.params}
    values['operation.mode'] = 'none'       # V comes from the route, sample block by block
    return build_model(values)


def route_squeal(route: Any, timeline: Any) -> list[dict]:
    """The squeal intervals of a route run with where they lie on the route: position at
    start and end and the smallest radius (track routes), the largest angle of attack
    and V within."""
    return _on_route(route, timeline.intervals)


def route_summary(route: Any, timeline: Any) -> dict[str, list[dict]]:
    """A route run's summary entries: ``route_squeal`` (:func:`route_squeal`), and
    ``route_blow_ups`` when the iteration diverged on the route (the timeline's episodes
    with a divergence, no squeal, placed on the route as the squeal intervals are)."""
    out = {'route_squeal': route_squeal(route, timeline)}
    if timeline.blow_ups:
        out['route_blow_ups'] = _on_route(route, timeline.blow_ups)
    return out


def _on_route(route: Any, intervals: list) -> list[dict]:
    import numpy as np
    out = []
    for iv in intervals:
        st = route.states(np.linspace(iv.start_s, iv.end_s, 201))
        row = iv.as_dict()
        if route.kind == 'track':
            row.update(start_position_m=float(st['position'][0]),
                       end_position_m=float(st['position'][-1]),
                       min_radius_m=float(np.min(st['radius'])))
        row.update(max_angle_of_attack_rad=float(np.max(st['angle_of_attack'])),
                   max_crabbing_speed_m_per_s=float(np.max(st['crabbing_speed'])))
        out.append(row)
    return out
