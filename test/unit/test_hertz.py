"""The Hertz contact ellipse (squeal_ros.model.hertz)."""
import math

import pytest
from scipy import integrate

from squeal_ros.model.hertz import contact_modulus, ellipse, wheel_rail_ellipse
from squeal_ros.params import ParameterError

E_STAR = contact_modulus(2e11, 0.3, 2e11, 0.3)


def test_circular_limit():
    """A = B = 1/(2R): a = b = (3 P R/(4 E*))^(1/3), the sphere on a flat."""
    R, P = 0.4, 5e4
    c = ellipse(P, 0.5 / R, 0.5 / R, E_STAR)
    assert c.a == pytest.approx((3 * P * R / (4 * E_STAR)) ** (1 / 3), rel=1e-12)
    assert c.b == c.a
    assert c.max_pressure == pytest.approx(3 * P / (2 * math.pi * c.a ** 2), rel=1e-12)


def _displacement(c, x, y):
    """Boussinesq: u_z(x, y) = (1/(π E*)) ∫∫ p/r dA, in polar coordinates about (x, y)."""
    def inner(theta):
        dx, dy = math.cos(theta), math.sin(theta)
        qa = (dx / c.a) ** 2 + (dy / c.b) ** 2
        qb = 2 * (x * dx / c.a ** 2 + y * dy / c.b ** 2)
        qc = (x / c.a) ** 2 + (y / c.b) ** 2 - 1
        smax = (-qb + math.sqrt(qb * qb - 4 * qa * qc)) / (2 * qa)
        def p(s):
            u = 1 - ((x + s * dx) / c.a) ** 2 - ((y + s * dy) / c.b) ** 2
            return c.max_pressure * math.sqrt(max(u, 0.0))
        return integrate.quad(p, 0, smax, epsabs=0, epsrel=1e-11, limit=200)[0]
    return integrate.quad(inner, 0, 2 * math.pi, epsabs=0, epsrel=1e-11, limit=200)[0] \
        / (math.pi * E_STAR)


@pytest.mark.parametrize('A, B', [(1.5, 1.6667), (1.5, 6.0), (4.0, 1.0)])
def test_the_ellipse_closes_the_gap(A, B):
    """The ellipsoidal pressure's displacement (integrated numerically, no elliptic
    integrals) equals δ - A x² - B y² inside the ellipse, as Hertz theory requires."""
    c = ellipse(4e4, A, B, E_STAR)
    u0 = _displacement(c, 0.0, 0.0)
    for f in (0.4, 0.8):
        assert u0 - _displacement(c, f * c.a, 0.0) == pytest.approx(A * (f * c.a) ** 2, rel=1e-6)
        assert u0 - _displacement(c, 0.0, f * c.b) == pytest.approx(B * (f * c.b) ** 2, rel=1e-6)
        xy = (0.5 * f * c.a, 0.5 * f * c.b)
        assert u0 - _displacement(c, *xy) == pytest.approx(A * xy[0] ** 2 + B * xy[1] ** 2,
                                                           rel=1e-6)


def test_greenwoods_estimate_of_the_ratio():
    """a/b ≈ (B/A)^(2/3) (Greenwood, J. Tribol. 107, 1985): within 4 % for B/A up to 10."""
    for ratio in (1.1, 2.0, 5.0, 10.0):
        c = ellipse(4e4, 1.0, ratio, E_STAR)
        assert c.a / c.b == pytest.approx(ratio ** (2 / 3), rel=0.04)
        assert c.a > c.b                      # the long axis lies along the flatter direction


def test_wheel_on_rail():
    """Tread contact: x rolling (wheel r0, straight rail), y lateral (profile, rail head)."""
    c = wheel_rail_ellipse(4e4, 0.33, 0.0, 0.3, 2e11, 0.3)
    ref = ellipse(4e4, 0.5 / 0.33, 0.5 / 0.3, E_STAR)
    assert (c.a, c.b) == (ref.a, ref.b)
    flatter = wheel_rail_ellipse(4e4, 0.33, -0.5, 0.3, 2e11, 0.3)   # a worn, concave tread
    assert flatter.b > c.b
    with pytest.raises(ParameterError) as err:                     # conforming: no Hertz
        wheel_rail_ellipse(4e4, 0.33, -0.25, 0.3, 2e11, 0.3)
    assert err.value.name == 'contact.wheel_transverse_radius'
    with pytest.raises(ParameterError) as err:
        wheel_rail_ellipse(4e4, 0.0, 0.0, 0.3, 2e11, 0.3)
    assert err.value.name == 'contact.rolling_radius'
