"""The wheel node with the hold schemes: offline-identical stream and sound
pressure, runtime switch."""
import threading

import numpy as np
from rclpy.parameter import Parameter
from std_msgs.msg import Float64MultiArray

from squeal_ros.model.iteration import Simulator
from squeal_ros.model.sound_replay import PressureStream
from squeal_ros.model.system import build_model
from squeal_ros.nodes.blocks import read_block
from squeal_ros.nodes.wheel import BLOCK_QOS

from wheel_probe import DT, sample_index


def test_quadratic_hold_stream_equals_offline_run_and_switches_at_runtime(harness):
    wheel, probe = harness(autostart=False, real_time_factor=0.0,
                           integration='quadratic_hold')
    sound, lock = [], threading.Lock()

    def on_sound(msg):
        t, p = read_block(msg)
        with lock:
            sound.append((t.copy(), p.copy()))

    probe.node.create_subscription(Float64MultiArray, 'sound_pressure', on_sound, BLOCK_QOS)
    probe.wait_matched()
    probe.wait(lambda: wheel._sound.pub.get_subscription_count() >= 1, 10, 'sound discovery')
    wheel.start()
    probe.wait(lambda: len(probe.blocks()) >= 40 and len(sound) >= 20, 30, '40 blocks')
    got = probe.blocks()
    with lock:
        got_p = list(sound)
    ref = Simulator(build_model({'integration': 'quadratic_hold'}))
    ps = PressureStream()
    ps.before(ref)
    n_total = max(max(sample_index(t) + len(t) for _, t, _, _ in got),
                  max(sample_index(t) + len(t) for t, _ in got_p))
    offline = ref.advance(n_total)
    p_off = ps.pressure(offline)
    for _, t, x, _ in got:
        k = sample_index(t)
        assert np.array_equal(x, offline.velocity[k:k + len(x)]), f'block at sample {k}'
    # the sound pressure is the replay of the quadratic hold's own update (before: none)
    scale = np.max(np.abs(p_off))
    assert scale > 0
    for t, p in got_p:
        k = sample_index(t)
        np.testing.assert_allclose(p, p_off[k:k + len(p)], rtol=0, atol=1e-9 * scale,
                                   err_msg=f'sound block at sample {k}')
    # switch to the linear hold while streaming; a bad name is refused, state kept
    (res,) = wheel.set_parameters([Parameter('integration', value='linear_hold')])
    assert res.successful, res.reason
    probe.wait(lambda: wheel.model.integration == 'linear_hold', 5, 'scheme swap')
    (res,) = wheel.set_parameters([Parameter('integration', value='euler')])
    assert not res.successful and 'integration' in res.reason and '\n' not in res.reason
    assert wheel.model.integration == 'linear_hold'
    n_now = len(probe.blocks())
    n_now_sample = wheel.sample

    def sound_after():
        with lock:
            return [p for t, p in sound if sample_index(t) >= n_now_sample]

    probe.wait(lambda: len(probe.blocks()) > n_now + 20 and len(sound_after()) >= 10, 20,
               'stream and sound after the swap')
    wheel.stop()
    blocks = probe.blocks()      # fast mode may drop blocks in transit: check each one
    for _, t, x, _ in blocks:
        assert np.array_equal(t, (sample_index(t) + np.arange(len(t))) * DT)
        assert np.all(np.isfinite(x))
    assert wheel.sample > n_total
    tail = np.concatenate([x for _, _, x, _ in blocks[-20:]])
    assert np.all(np.isfinite(tail)) and 10e-6 < np.max(np.abs(tail)) < 70e-6
    # the sound pressure goes on under the linear hold (its replay, rebuilt at the swap)
    after = sound_after()
    assert len(after) >= 10 and all(np.all(np.isfinite(p)) for p in after)
    rms_before = np.sqrt(np.mean(np.concatenate([p for _, p in got_p[-10:]]) ** 2))
    rms_after = np.sqrt(np.mean(np.concatenate(after[-10:]) ** 2))
    assert abs(rms_after / rms_before - 1) < 0.2
