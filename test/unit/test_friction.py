"""Friction characteristics (Section 2.1, eqs 5.1-5.2)."""
import numpy as np
import pytest

from squeal_ros.model.friction import continuous_delta_v, law_from_params
from squeal_ros.params import ParameterError, defaults

V = 50e-6


def law(**kw):
    values = defaults()
    values.update({k.replace('__', '.'): v for k, v in kw.items()})
    return law_from_params(values)


def test_linear_law_is_eq_5_1():
    f = law(friction__law='linear')
    v = np.array([-1e-4, 0.0, 3e-5, 2e-4])
    assert np.allclose(f(v, V), 1.06929 + 15000 * v, rtol=0, atol=1e-12)


def test_stick_slip_continuous_reading():
    f = law(friction__law='stick_slip')
    dv = f.delta_v(V)
    assert dv == pytest.approx(15.8e-6, rel=0.01)         # NOTES.md
    assert dv == pytest.approx(continuous_delta_v(1.06929, 15000, -1e5, V))
    eps = 1e-12
    for edge in (V - dv, V + dv):                          # no jumps at the band edges
        assert abs(f(edge - eps, V) - f(edge + eps, V)) < 1e-6
    v = np.linspace(-2e-4, 3e-4, 1001)
    assert np.allclose(f(V + (v - V), V), -f(V - (v - V), V), atol=1e-9)  # antisymmetric
    assert f(0.0, V) == pytest.approx(1.06929)            # slip branch F0 + gamma v
    assert f(V, V) == 0.0
    assert f(V + 1e-6, V) == pytest.approx(-1e5 * 1e-6)   # stick branch Gamma (v - V)


def test_stick_band_follows_crabbing_speed():
    f = law(friction__law='stick_slip')
    assert f.delta_v(25e-6) == pytest.approx(continuous_delta_v(1.06929, 15000, -1e5, 25e-6))
    edge = 25e-6 - f.delta_v(25e-6)
    assert abs(f(edge - 1e-12, 25e-6) - f(edge + 1e-12, 25e-6)) < 1e-6


def test_explicit_delta_v_gives_eq_5_2_as_printed():
    f = law(friction__law='stick_slip', friction__delta_v=5e-6)
    assert f(V - 5.1e-6, V) == pytest.approx(1.06929 + 15000 * (V - 5.1e-6))
    assert f(V - 4.9e-6, V) == pytest.approx(-1e5 * -4.9e-6)


def test_coulomb_limits():
    f = law(friction__law='coulomb', friction__regularisation_speed=1e-7)
    assert f(0.0, V) == pytest.approx(1.06929)
    assert f(2 * V, V) == pytest.approx(-1.06929)
    assert f(V, V) == 0.0


def test_bowed_string_curve():
    kw = dict(friction__law='bowed_string', friction__normal_load=2.0, friction__mu_static=0.8,
              friction__mu_dynamic=0.3, friction__reference_speed=1e-5)
    f = law(**kw)
    assert f(-1.0, V) == pytest.approx(2.0 * 0.3, rel=1e-3)   # mu_d N at high sliding speed
    v = np.linspace(V - 3e-4, V + 3e-4, 60001)
    F = f(v, V)
    assert np.max(np.abs(np.diff(F))) < 0.01                  # continuous (stick meets slip)
    slip = v < V - 5e-5
    assert np.all(np.diff(F[slip]) > 0)                       # falling friction: dF/dv > 0
    stiff = law(**kw, friction__stick_slope=-1e9)             # stiff stick: peak -> mu_s N
    assert np.max(stiff(np.linspace(V - 1e-7, V, 100001), V)) == pytest.approx(1.6, rel=0.01)


def test_creep_curve_rises_saturates_and_falls():
    f = law(friction__law='creep_curve', friction__normal_load=1000.0,
            friction__rolling_speed=1.0, friction__mu_static=0.4, friction__mu_dynamic=0.2,
            friction__saturation_creepage=0.002, friction__falling_creepage=0.01)
    xi = np.array([0.001, 0.002, 0.01, 1.0])
    mu = f(V - xi * 1.0, V) / 1000.0                        # v = V - xi U
    assert mu[1] == pytest.approx(0.4)                      # saturation at xi_sat
    assert mu[0] == pytest.approx(0.4 * 0.5 * 1.5)
    assert mu[1] > mu[2] > mu[3] and mu[3] == pytest.approx(0.2, rel=1e-6)
    assert f(V + 0.01, V) == pytest.approx(-f(V - 0.01, V))  # sign follows creepage
    assert f.slope(V - 0.01, V) > 0                         # negative damping when falling


def test_slope_is_gamma_on_the_slip_branch():
    assert law(friction__law='stick_slip').slope(0.0, V) == pytest.approx(15000, rel=1e-6)
    assert law(friction__law='linear', friction__gamma=-20.0).slope(0.0, V) == \
        pytest.approx(-20.0, rel=1e-6)


def test_stick_slip_needs_gamma_above_stick_slope():
    with pytest.raises(ParameterError, match='friction.gamma'):
        law(friction__law='stick_slip', friction__gamma=-2e5)
