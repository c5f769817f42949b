"""The one ring-down judgement of the verdict, the streamed verdict and the route timeline."""
import math

from squeal_ros.analysis.tonal import MAX_DECAY_DB, decaying, ring_down_db, tone_decays


def test_a_mode_that_grows_at_the_point_in_force_does_not_ring_down():
    """config/route_tight_curve.yaml, 0.70-0.75 s: V falls from 49.9 to 25 um/s, mode (3,1)
    grows (+484 1/s), and its limit cycle falls by 3.5 dB with V: squeal, no decay."""
    assert decaying(-3.51, MAX_DECAY_DB)             # the fixed 1 dB alone would say decay
    assert not tone_decays(-3.51, 483.9, 0.05)
    assert not tone_decays(-3.51, 0.0, 0.05)


def test_a_mode_that_decays_is_judged_by_its_own_ring_down():
    """A lightly damped mode (-5.27 1/s) rings down by 1.14 dB over 50 ms: a fall of half
    of that is a decay, a steady tone is not; without an analysis the 1 dB decides."""
    ring = ring_down_db(-5.27, 0.05)
    assert ring == 10 * math.log10(math.e) * -5.27 * 0.05
    assert tone_decays(0.6 * ring, -5.27, 0.05)
    assert tone_decays(-0.98, -5.27, 0.05)          # within 1 dB, but half its ring-down
    assert not tone_decays(-0.98, None, 0.05)       # no analysis: the 1 dB only
    assert tone_decays(-1.2, None, 0.05)
    assert not tone_decays(-0.1, -5.27, 0.05)
    assert not tone_decays(math.nan, -5.27, 0.05)    # not judged
