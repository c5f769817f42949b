"""``demo``: wheel + spectrum + controller in one process, squeal appearing and suppressed.

``squeal demo [--duration S] [--strategy NAME] [--control-on S] [--control-off S]
[--plot run.png] [--view [--view-port P]] [--ros-args --params-file config/wheel.yaml]``
(what ``make run`` runs) starts the three nodes on one executor and prints a status line twice a
second: simulation time, squeal frequency, level and mode (from the spectrum
node, which names the tone from the wheel's own modal set) and the controller's last
action.  With a vehicle (``vehicle.file``) the level is the A-weighted level at the
receiver [dB(A)] and a route's position, speed and V read in m, km/h and m/s.  The
wheel starts squealing on the given case; the controller is switched on at
``--control-on`` and off at ``--control-off`` (simulation time), so the squeal is seen
to appear, be
suppressed and return.  The run ends with a summary of the squeal level in each
phase and, with ``--plot``, a plot of the whole run.

With ``--view`` the view node (:mod:`squeal_ros.nodes.view`) joins them: the run
can be watched and heard live in Foxglove on ws://127.0.0.1:8765.

Strategies are those of the controller node.  ``active`` needs a short loop
delay, so for it the wheel runs in lockstep with 0.15 ms blocks (slower than real
time); the others run at the wheel's real_time_factor.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time

import numpy as np
import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from std_msgs.msg import Bool, Float64, Float64MultiArray, Int32MultiArray, String

from squeal_ros.analysis import analyze_frame
from squeal_ros.analysis.verdict import finite_or_none
from squeal_ros.params.controller import CONTROLLER_STRATEGIES
from squeal_ros.params import ParameterError
from squeal_ros.io.paths import PLOT_SUFFIXES, check_output_file
from .blocks import BlockError, read_block
from .controller import ControllerNode
from .entry import StartError, check_node_args, init_rclpy, warn_unused_params_files
from .stop_signals import (ctrl_c_ends_spin, install_stop_signals, restore_stop_signals,
                           stop_requested)
from .spectrum import SpectrumNode
from .qos import MONITOR_QOS, OUTPUT_QOS
from .wheel import WheelNode


class Monitor(Node):
    """Collects the streams and verdicts the status lines and the summary show."""

    def __init__(self, vehicle: bool = False, **kwargs):
        super().__init__('demo_monitor', **kwargs)
        self.vehicle = bool(vehicle)     # a vehicle file: dB(A), m and km/h (status_line)
        self.t: list[np.ndarray] = []
        self.v: list[np.ndarray] = []
        self.F: list[np.ndarray] = []
        self.sim_time = 0.0
        self.frequency = float('nan')
        self.level = float('nan')
        self.mode = (-1, -1)
        self.squealing = False
        self.action = 'off'
        self.route_state: list[float] | None = None      # route node's route_state, if any
        self.level_a = float('nan')
        self.create_subscription(Float64MultiArray, 'route_state',
                                 lambda m: setattr(self, 'route_state', list(m.data)), OUTPUT_QOS)
        self.create_subscription(Float64, 'sound_level_a',
                                 lambda m: setattr(self, 'level_a', m.data), OUTPUT_QOS)
        self.create_subscription(Float64MultiArray, 'contact_velocity', self._on_v, MONITOR_QOS)
        self.create_subscription(Float64MultiArray, 'friction_force', self._on_F, MONITOR_QOS)
        self.create_subscription(Float64, 'squeal_frequency',
                                 lambda m: setattr(self, 'frequency', m.data), OUTPUT_QOS)
        self.create_subscription(Float64, 'squeal_level',
                                 lambda m: setattr(self, 'level', m.data), OUTPUT_QOS)
        self.create_subscription(Int32MultiArray, 'squeal_mode',
                                 lambda m: setattr(self, 'mode', tuple(m.data[:2])), OUTPUT_QOS)
        self.create_subscription(Bool, 'squealing',
                                 lambda m: setattr(self, 'squealing', m.data), OUTPUT_QOS)
        self.create_subscription(String, 'controller_status', self._on_status, OUTPUT_QOS)

    def _on_v(self, msg) -> None:
        try:
            t, v = read_block(msg)
        except BlockError:
            return
        self.t.append(t)
        self.v.append(v)
        self.sim_time = float(t[-1])

    def _on_F(self, msg) -> None:
        try:
            self.F.append(read_block(msg)[1])
        except BlockError:
            pass

    def _on_status(self, msg) -> None:
        try:
            self.action = json.loads(msg.data)['action']
        except (ValueError, KeyError):
            self.action = msg.data

    def status_line(self, phase: str) -> str:
        """One status line: time, where on the route (with ``--route``), the tone and its
        mode, the spectrum node's verdict and the controller's last action.  The tone's
        level is the contact velocity's [dB re 1e-9 m/s] on the lab disc; with a vehicle
        it is the A-weighted level at the receiver [dB(A)], as ``squeal assess`` gives it,
        and the route reads in m and km/h."""
        mode = f'({self.mode[0]},{self.mode[1]})' if self.mode[0] >= 0 else '  -  '
        level_a = f'{self.level_a:6.1f}' if math.isfinite(self.level_a) else '     -'
        if not self.level >= 0:   # without excitation noise a silent disc has no tone to name
            tone, mode = '      - Hz  < 0 dB', '  -  '
        elif self.vehicle:
            tone = f'{self.frequency:7.1f} Hz {level_a} dB(A)'
        else:
            tone = f'{self.frequency:7.1f} Hz {self.level:5.1f} dB'
        where = ''
        if self.route_state is not None:     # [t, s, curvature, U, psi, V, creepage]
            _, s, kappa, U, _, V, _ = self.route_state
            if self.vehicle:
                radius = f'R {1 / kappa:6.4g} m' if kappa > 0 else 'straight  '
                where = f'at {s:7.2f} m, {radius}, U {U * 3.6:5.1f} km/h, V {V:6.3f} m/s | '
            else:
                radius = f'R {1 / kappa:7.3g} m' if kappa > 0 else 'straight   '
                where = (f'at {s * 1e3:8.4g} mm, {radius}, V {V * 1e6:6.2f} um/s, '
                         f'{level_a} dB(A) | ')     # '-' until the first spectrum window
        return (f't = {self.sim_time:6.2f} s | {where}{tone} '
                f'mode {mode} | {"SQUEAL" if self.squealing else "quiet "} | control {phase}: '
                f'{self.action}')

    def run(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        t = np.concatenate(self.t) if self.t else np.zeros(0)
        v = np.concatenate(self.v) if self.v else np.zeros(0)
        F = np.concatenate(self.F) if self.F else np.zeros(0)
        n = min(len(t), len(F)) if len(F) else len(t)
        return t[:n], v[:n], (F[:n] if len(F) else None)


def phase_levels(t: np.ndarray, v: np.ndarray, phases: list[tuple[str, float, float]],
                 tail: float = 0.5) -> list[dict]:
    """Squeal tone level [dB re 1e-9 m/s] over the last ``tail`` s of each phase."""
    out = []
    if len(t) < 2:
        return out
    fs = 1.0 / (t[1] - t[0])
    for name, start, end in phases:
        sel = (t >= max(start, end - tail)) & (t < end)
        if sel.sum() < int(0.05 * fs):
            continue
        fr = analyze_frame(v[sel], fs)
        out.append({'phase': name, 'from_s': start, 'to_s': end,
                    'frequency_hz': fr.frequency_hz, 'tone_level_db': fr.tone_level_db,
                    'level_db': fr.level_db})
    return out


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog='squeal demo',
                                description=__doc__.split('\n\n')[0].replace('``', ''))
    p.add_argument('--duration', type=float, default=16.0, help='simulated seconds (16)')
    p.add_argument('--strategy', choices=CONTROLLER_STRATEGIES, default='friction_modifier')
    p.add_argument('--control-on', type=float, default=4.0, help='sim time control starts (4)')
    p.add_argument('--control-off', type=float, default=11.0,
                   help='sim time control stops (11); >= duration keeps it on')
    p.add_argument('--noise-psd', type=float, default=1e-10, metavar='S',
                   help='PSD of a white contact force (rail roughness) [N^2/Hz], so that a '
                   'quiet wheel has a noise floor (1e-10, about 3 mN rms at 6 us); 0 = none')
    p.add_argument('--plot', metavar='RUN.png', help='plot of the whole run')
    p.add_argument('--force', action='store_true',
                   help='overwrite an existing --plot file (default: refused)')
    p.add_argument('--route', metavar='ROUTE.yaml', help='drive V from a route (route node); '
                   'the status line shows position, radius, V and the A-weighted level')
    p.add_argument('--json', action='store_true', help='print the summary as JSON')
    p.add_argument('--view', action='store_true',
                   help='also run the view node: watch and hear the run in Foxglove')
    p.add_argument('--view-port', type=int, default=8765, metavar='PORT',
                   help='port of the view on 127.0.0.1 (8765)')
    return p


def run_demo(opts, context=None, files=()) -> dict:
    """Run the demo (nodes on one executor); return the summary dict."""
    wheel_over = [Parameter('excitation.noise_psd', value=float(getattr(opts, 'noise_psd', 0.0)))]
    if opts.strategy == 'active':
        wheel_over += [Parameter('lockstep', value=True),
                       Parameter('lockstep_timeout', value=2.0),
                       Parameter('block_duration', value=0.00015)]
    ctl_over = [Parameter('strategy', value=opts.strategy), Parameter('enabled', value=False),
                Parameter('release_after', value=3600.0)]
    kw = {'context': context} if context is not None else {}
    for name in ('wheel', 'spectrum', 'controller', 'demo_monitor', 'route', 'view'):
        # the status lines say what matters; keep warnings and errors only
        rclpy.logging.set_logger_level(name, rclpy.logging.LoggingSeverity.WARN)
    nodes = []
    try:
        if getattr(opts, 'route', None):
            from .route import RouteNode
            route = RouteNode(parameter_overrides=[Parameter('route_file', value=opts.route)],
                              **kw)
            nodes.append(route)
            wheel_over.append(Parameter('crabbing_speed', value=route.route.state(0.0)
                                        .crabbing_speed))
        else:   # one process, one GIL: the sound stream only where the status line shows it
            wheel_over.append(Parameter('publish_sound_pressure', value=False))
        wheel = WheelNode(autostart=False, parameter_overrides=wheel_over, **kw)
        nodes.append(wheel)
        warn_unused_params_files(wheel, files)
        vehicle = bool(wheel.get_parameter('vehicle.file').value)
        if vehicle and not getattr(opts, 'route', None):     # its level is in dB(A)
            wheel.set_parameters([Parameter('publish_sound_pressure', value=True)])
        # the wheel's model names the tone and judges its decay (files and overrides went
        # to the wheel): at once from the wheel, then through its parameters (a new V)
        name = wheel.get_fully_qualified_name()
        spectrum = SpectrumNode(parameter_overrides=[Parameter('wheel_node', value=name)], **kw)
        spectrum.use_modes(wheel.model.modes, f'node {name}', wheel.model)
        nodes.append(spectrum)
        controller = ControllerNode(parameter_overrides=ctl_over, **kw)
        nodes.append(controller)
        monitor = Monitor(vehicle=vehicle, **kw)
        nodes.append(monitor)
        if getattr(opts, 'view', False):
            from .view import ViewNode
            view = ViewNode(parameter_overrides=[Parameter('port', value=opts.view_port)], **kw)
            nodes.append(view)
            print(f'squeal demo: Foxglove view on ws://127.0.0.1:{view.port} (open it in '
                  'Foxglove: Open connection > Foxglove WebSocket; layout '
                  'config/foxglove_layout.json)', flush=True)
        executor = SingleThreadedExecutor(**kw)
        for n in nodes:
            executor.add_node(n)
        with ctrl_c_ends_spin():
            t_settle = time.monotonic()
            while time.monotonic() - t_settle < 1.0 and not stop_requested():  # discovery
                executor.spin_once(timeout_sec=0.02)
            wheel.start()
            rtf = wheel.get_parameter('real_time_factor').value or 50.0
            speed = rtf if opts.strategy != 'active' else 0.05
            deadline = time.monotonic() + opts.duration / speed * 3 + 30
            phase, next_line = 'off', 0.0
            print(f'squeal demo: strategy {opts.strategy}, control on at {opts.control_on:g} s, '
                  f'off at {opts.control_off:g} s, {opts.duration:g} s in all', flush=True)
            while (monitor.sim_time < opts.duration and time.monotonic() < deadline
                   and not stop_requested()):
                executor.spin_once(timeout_sec=0.02)
                t = monitor.sim_time
                want = 'on' if opts.control_on <= t < opts.control_off else 'off'
                if want != phase:
                    controller.set_parameters([Parameter('enabled', value=want == 'on')])
                    phase = want
                if time.monotonic() >= next_line:
                    print(monitor.status_line(phase), flush=True)
                    next_line = time.monotonic() + 0.5
        if stop_requested():
            raise KeyboardInterrupt
        wheel.stop()
        t, v, F = monitor.run()
        phases = [('before', 0.0, min(opts.control_on, opts.duration)),
                  ('control on', opts.control_on, min(opts.control_off, opts.duration)),
                  ('after', opts.control_off, opts.duration)]
        levels = phase_levels(t, v, [p for p in phases if p[2] > p[1]])
        summary = {'strategy': opts.strategy, 'simulated_s': monitor.sim_time,
                   'phases': levels, 'controller_actions': [a['action'] for a in
                                                            controller.actions]}
        by = {x['phase']: x['tone_level_db'] for x in levels}
        if 'before' in by and 'control on' in by:
            summary['level_drop_db'] = by['before'] - by['control on']
        if opts.plot and len(t):
            from squeal_ros.io.plotting import plot_run
            on = [(opts.control_on, min(opts.control_off, monitor.sim_time),
                   f'control on ({opts.strategy})')] if opts.control_on < monitor.sim_time else []
            plot_run(opts.plot, t, v, F, modes=wheel.model.modes, spans=on,
                     title=f'squeal demo, strategy {opts.strategy}')
            summary['plot'] = opts.plot
        return summary
    finally:
        with ctrl_c_ends_spin():     # a second Ctrl-C must not cut the teardown short
            for n in nodes:
                n.destroy_node()


def _level(db: float) -> str:
    # without excitation noise a suppressed squeal decays to numerical zero
    return f'{db:6.1f} dB' if db >= 0 else '  < 0 dB (decayed to rest)'


def _print_summary(summary: dict) -> None:
    print('\nsummary: squeal tone level in the last 0.5 s of each phase (dB re 1e-9 m/s)')
    for p in summary['phases']:
        print(f"  {p['phase']:<11} {p['from_s']:6.2f}-{p['to_s']:6.2f} s: "
              f"{p['frequency_hz']:7.1f} Hz, {_level(p['tone_level_db'])}")
    if 'level_drop_db' in summary:
        drop = summary['level_drop_db']
        text = f'{drop:.1f} dB' if drop < 200 else 'more than 200 dB (to rest)'
        print(f"  control ({summary['strategy']}) lowered the squeal by {text}")
    for a in summary['controller_actions']:
        print(f'  controller: {a}')
    if 'plot' in summary:
        print(f"  plot: {summary['plot']}")


def check_options(opts) -> None:
    """Refuse demo options that cannot make a run, before anything starts.

    Raises
    ------
    ParameterError
        Naming the option: --duration not > 0, control phases out of order, a
        --plot path that cannot be written.
    """
    if not (math.isfinite(opts.duration) and opts.duration > 0):
        raise ParameterError('--duration', f'{opts.duration:g} is not allowed; allowed: '
                             '(0, inf) s')
    for name in ('control_on', 'control_off'):
        value = getattr(opts, name)
        if not (math.isfinite(value) and value >= 0):
            raise ParameterError('--' + name.replace('_', '-'), f'{value:g} is not allowed; '
                                 'allowed: [0, inf) s')
    if opts.control_off <= opts.control_on:
        raise ParameterError('--control-off', f'{opts.control_off:g} s is not after '
                             f'--control-on {opts.control_on:g} s; allowed: > --control-on')
    if opts.plot:
        check_output_file(opts.plot, '--plot', PLOT_SUFFIXES, overwrite=opts.force)


def main(args=None) -> int:
    """Entry point of ``demo`` / ``squeal demo`` / ``make run``."""
    args = list(sys.argv if args is None else args)
    try:
        files, other = check_node_args(args, 'demo', own_args=True)
        opts = _parser().parse_args(other)
        check_options(opts)
        install_stop_signals()
        init_rclpy(args, 'demo')
    except StartError as err:
        restore_stop_signals()
        print(err, file=sys.stderr)
        return 2
    except ParameterError as err:
        print(f'demo: invalid argument: {err}', file=sys.stderr)
        return 2
    code = 0
    try:
        summary = run_demo(opts, files=files)
        if opts.json:
            print(json.dumps(finite_or_none(summary), indent=2))
        else:
            _print_summary(summary)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except ParameterError as err:
        print(f'demo: invalid parameter: {err}', file=sys.stderr)
        code = 2
    finally:
        with ctrl_c_ends_spin():     # a second Ctrl-C must not cut the teardown short
            rclpy.try_shutdown()
        restore_stop_signals()
    return code


if __name__ == '__main__':
    sys.exit(main())
