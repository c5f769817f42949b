"""The wheel node streams an FE wheel's modes (modes.source 'fe') exactly as offline."""
import numpy as np

from squeal_ros.model.iteration import Simulator
from squeal_ros.model.system import build_model

from wheel_probe import sample_index

FE = {'modes.source': 'fe', 'wheel.file': 'config/wheels/paper_disc.yaml', 'wheel.m_max': 4,
      'wheel.f_max': 12000.0, 'modes.normalisation': 'point_mobility',
      'wheel.loss_factor': 0.02, 'friction.law': 'linear', 'friction.gamma': 5.0}


def test_fe_wheel_node_fast_mode_equals_offline_run(harness, tmp_path,
                                                    monkeypatch):
    monkeypatch.setenv('SQUEAL_CACHE_DIR', str(tmp_path / 'cache'))
    build_model(FE)                        # solve (or load) before the node starts
    wheel, probe = harness(autostart=False, real_time_factor=0.0,
                           **{k.replace('.', '__'): v for k, v in FE.items()})
    assert wheel.model.modes.family is not None and len(wheel.model.modes) == 6
    probe.wait_matched()
    wheel.start()
    probe.wait(lambda: len(probe.blocks()) >= 20, 30, '20 blocks')
    wheel.stop()
    got = probe.blocks()
    ref = Simulator(build_model(FE)).advance(max(sample_index(t) + len(t)
                                                 for _, t, _, _ in got))
    for _, t, x, _ in got:
        k = sample_index(t)
        assert np.array_equal(x, ref.velocity[k:k + len(x)]), f'block at sample {k}'
    assert np.max(np.abs(ref.velocity)) > 0
