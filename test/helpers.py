"""Small independent oracles used by the physics tests (deliberately not the package's),
and a threaded executor spinner for the node tests."""
import threading
import time

import numpy as np

from squeal_ros.cli import main as squeal_main
from squeal_ros.model.system import build_model
from squeal_ros.params.paramfile import resolve

ROOT = __file__.rsplit('/test/', 1)[0]


def config(name: str) -> str:
    """Path of a shipped params file."""
    return f'{ROOT}/config/{name}'


def case_model(*files: str, **overrides):
    """Model from shipped params files plus overrides given as name=value (dots as __)."""
    values = resolve([config(f) for f in files])
    values.update({k.replace('__', '.'): v for k, v in overrides.items()})
    return build_model(values)


def dominant_frequency(x: np.ndarray, dt: float, pad: int = 16) -> float:
    """Frequency [Hz] of the largest peak of a Hann-windowed, zero-padded FFT."""
    x = np.asarray(x) - np.mean(x)
    n = len(x) * pad
    spec = np.abs(np.fft.rfft(x * np.hanning(len(x)), n))
    spec[0] = 0
    return float(np.fft.rfftfreq(n, dt)[np.argmax(spec)])


def band_amplitude(x: np.ndarray, dt: float, f0: float, rel_width: float = 0.03) -> float:
    """Peak FFT amplitude of x within f0 (1 ± rel_width)."""
    x = np.asarray(x) - np.mean(x)
    n = len(x) * 4
    spec = np.abs(np.fft.rfft(x * np.hanning(len(x)), n))
    f = np.fft.rfftfreq(n, dt)
    sel = np.abs(f - f0) <= rel_width * f0
    return float(spec[sel].max())


class Spinner:
    """Spin an executor on a thread; stop by flag and join before shutting it down.

    (``Executor.shutdown`` from another thread while ``spin`` waits destroys the
    executor's guard condition under the waiting thread.)
    """

    def __init__(self, executor):
        self.executor = executor
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self._spin, daemon=True)
        self.thread.start()

    def _spin(self):
        while not self.stop.is_set():
            self.executor.spin_once(timeout_sec=0.02)

    def close(self):
        self.stop.set()
        self.thread.join(timeout=10)
        self.executor.shutdown()


def decay_ratio(params, duration: float = 0.5) -> float:
    """rms of the contact velocity over the last 50 ms of a run from rest against its rms
    over 0.10-0.15 s: < 1 where the wheel rings down, about 1 or more where it squeals."""
    from squeal_ros.model.iteration import Simulator
    model = build_model(params)
    v = Simulator(model).advance(int(round(duration / model.time_step))).velocity
    n = int(round(0.05 / model.time_step))
    return float(np.sqrt(np.mean(v[-n:] ** 2)) / np.sqrt(np.mean(v[2 * n:3 * n] ** 2)))


#: one case of each friction law on the default disc (overrides of the defaults)
LAWS = {
    'linear': {'friction.law': 'linear'},
    'stick_slip': {},
    'coulomb': {'friction.law': 'coulomb', 'friction.regularisation_speed': 5e-6},
    'bowed_string': {'friction.law': 'bowed_string', 'friction.normal_load': 2.0,
                     'friction.reference_speed': 1e-5},
    'creep_curve': {'friction.law': 'creep_curve', 'friction.normal_load': 10.0,
                    'friction.rolling_speed': 0.01, 'friction.saturation_creepage': 1e-3,
                    'friction.falling_creepage': 5e-3, 'friction.mu_static': 0.3,
                    'friction.mu_dynamic': 0.2},
}


def measured_params(vehicle, measure: dict, radius: float, speed: float) -> dict:
    """``vehicle``'s parameters at ``radius`` [m] and ``speed`` [m/s] with one measure of
    ``squeal assess`` (an entry of its ``measures``) applied as the command checked it."""
    from squeal_ros.studies.assess import with_loss_factor
    kind, applied = measure['measure'], measure['applied']
    if kind == 'radius':
        return vehicle.at(applied, speed)
    if kind == 'speed':
        return vehicle.at(radius, applied)
    if kind == 'friction_set':
        return vehicle.at(radius, speed, **vehicle.with_friction(measure['value'][0]))
    return with_loss_factor(vehicle.at(radius, speed), applied)


def run_cli(capsys, *args):
    """``squeal <args>`` in this process: (exit status, stdout, stderr)."""
    code = squeal_main(list(args))
    out, err = capsys.readouterr()
    return code, out, err


def wait(predicate, timeout: float, what='condition', period: float = 0.02):
    """Poll ``predicate`` every ``period`` s until true; fail naming ``what`` (text, or a
    function giving it) after ``timeout`` s."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return
        time.sleep(period)
    what = what() if callable(what) else what
    raise AssertionError(f'timed out after {timeout} s waiting for {what}')


def one_line(err: str) -> str:
    """The one non-blank line of ``err`` (failing if there are more, or a traceback)."""
    lines = [ln for ln in err.strip().splitlines() if ln.strip()]
    assert len(lines) == 1, err
    assert 'Traceback' not in err
    return lines[0]


def write(tmp_path, name: str, text: str) -> str:
    """Write ``text`` to ``tmp_path/name``; its path."""
    path = tmp_path / name
    path.write_text(text)
    return str(path)


# held scalar inputs of the wheel: a value for burst index k, and how the wheel holds it
HELD = {
    'crabbing_speed': (lambda k: 40e-6 + k * 1e-9, lambda w: w.crabbing_speed),
    'control_force': (lambda k: k * 1e-3, lambda w: w.held_control_force),
    'rolling_speed': (lambda k: 0.05 + k * 1e-5, lambda w: w._values['friction.rolling_speed']),
}


def fitted_growth_rate(velocity, dt: float, t0: float, t1: float) -> float:
    """Slope of log |peak| of the velocity between t0 and t1 (one peak per half period)."""
    t = np.arange(len(velocity)) * dt
    sel = (t >= t0) & (t <= t1)
    x, tt = np.abs(velocity[sel]), t[sel]
    peaks = (x[1:-1] > x[:-2]) & (x[1:-1] >= x[2:])
    return np.polyfit(tt[1:-1][peaks], np.log(x[1:-1][peaks]), 1)[0]
