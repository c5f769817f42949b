"""Disc modes (Section 3, Appendix A) against Table 1 and the plate equations."""
import numpy as np
import pytest
from scipy import special

from squeal_ros.model.disc import Disc, disc_modes, green_amplitude, wavenumbers

TABLE1 = {  # (m, n): (f_mn [Hz], imag g_mn [1e-9 m/(N s)])
    (0, 1): (3020, 1969), (1, 1): (2922, 4124), (2, 1): (3655, 3472), (3, 1): (6482, 2141),
    (4, 1): (10980, 1409), (5, 1): (16770, 1020), (0, 2): (19170, 307), (1, 2): (20220, 580),
    (2, 2): (23560, 490), (3, 2): (29500, 379), (4, 2): (38050, 287), (5, 2): (48860, 224)}


@pytest.fixture(scope='module')
def table_modes():
    return disc_modes(Disc(), list(TABLE1))


def test_table1_frequencies_within_0p2_percent(table_modes):
    for mode in table_modes:
        f_paper = TABLE1[(mode.m, mode.n)][0]
        assert mode.frequency_hz == pytest.approx(f_paper, rel=2e-3), (mode.m, mode.n)


def test_table1_green_amplitudes_within_3_percent_paper_normalisation(table_modes):
    disc = Disc()
    a = disc.outer_radius
    for mode in table_modes:
        g = green_amplitude(disc, mode, a, 0.0, a, 0.0, 'paper')
        assert abs(g.real) < 1e-12
        assert g.imag * 1e9 == pytest.approx(TABLE1[(mode.m, mode.n)][1], rel=0.03)


def test_point_mobility_is_paper_over_r_squared_and_about_700_times_larger(table_modes):
    disc = Disc()
    a = disc.outer_radius
    mode = table_modes[3]
    g_paper = green_amplitude(disc, mode, a, 0, a, 0, 'paper')
    g_point = green_amplitude(disc, mode, a, 0, a, 0, 'point_mobility')
    assert g_point == pytest.approx(g_paper / a ** 2, rel=1e-12)
    assert 600 < abs(g_point) / abs(g_paper) < 800


def test_point_mobility_residue_matches_modal_mass():
    """g_point = R(r')^2 / (M omega eps pi int R^2 r dr): check against an independent quad."""
    from scipy import integrate
    disc = Disc()
    mode = disc_modes(disc, [(2, 1)])[0]
    integral, _ = integrate.quad(lambda r: mode.radial(r) ** 2 * r, disc.inner_radius,
                                 disc.outer_radius, epsabs=0, epsrel=1e-12)
    expected = mode.radial(disc.outer_radius) ** 2 / (
        disc.mass_per_area * mode.omega * np.pi * integral)
    g = green_amplitude(disc, mode, disc.outer_radius, 0, disc.outer_radius, 0,
                        'point_mobility')
    assert g.imag == pytest.approx(expected, rel=1e-9)


def test_radial_functions_satisfy_all_four_boundary_conditions(table_modes):
    disc = Disc()
    a, b, nu = disc.outer_radius, disc.inner_radius, disc.poisson_ratio
    for mode in table_modes:
        m, k = mode.m, mode.k
        R = lambda r, d=0, m=m, k=k, mode=mode: sum(c * f(m, k * r, d) * k ** d for c, f in zip(  # noqa: E731
            (1.0, mode.B, mode.C, mode.D), (special.jvp, special.ivp, special.yvp, special.kvp),
            strict=True))
        scale = max(abs(R(r)) for r in np.linspace(b, a, 50))
        assert abs(R(b)) < 1e-8 * scale
        assert abs(R(b, 1)) * (a - b) < 1e-7 * scale
        moment = R(a, 2) + nu / a * (R(a, 1) - m ** 2 * R(a) / a)
        shear = (R(a, 3) + R(a, 2) / a - R(a, 1) / a ** 2 - (2 - nu) * m ** 2 * R(a, 1) / a ** 2
                 + (3 - nu) * m ** 2 * R(a) / a ** 3)
        assert abs(moment) * a ** 2 < 1e-7 * scale
        assert abs(shear) * a ** 3 < 1e-7 * scale


def test_modes_of_same_order_are_orthogonal():
    disc = Disc()
    m1, m2 = disc_modes(disc, [(2, 1), (2, 2)])
    r = np.linspace(disc.inner_radius, disc.outer_radius, 20001)
    cross = np.trapezoid(m1.radial(r) * m2.radial(r) * r, r)
    assert abs(cross) < 1e-6 * np.sqrt(m1.norm_integral * m2.norm_integral)


def test_reciprocity_and_nodal_lines():
    disc = Disc()
    mode = disc_modes(disc, [(3, 1)])[0]
    g12 = green_amplitude(disc, mode, 0.03, 0.4, 0.038, 0.1, 'point_mobility')
    g21 = green_amplitude(disc, mode, 0.038, 0.1, 0.03, 0.4, 'point_mobility')
    assert g12 == pytest.approx(g21, rel=1e-12)
    # cos 3(phi - phi') = 0 on a nodal diameter
    assert abs(green_amplitude(disc, mode, 0.038, np.pi / 6, 0.038, 0.0)) < 1e-15


def test_wavenumbers_increase_and_frequency_scales_with_thickness():
    k = wavenumbers(Disc(), 0, 3)
    assert np.all(np.diff(k) > 0)
    f1 = disc_modes(Disc(), [(3, 1)])[0].frequency_hz
    f2 = disc_modes(Disc(thickness=0.006), [(3, 1)])[0].frequency_hz
    assert f2 == pytest.approx(2 * f1, rel=1e-9)   # omega ~ sqrt(B/M) ~ d


@pytest.mark.parametrize('kwargs', [dict(thickness=-1.0), dict(inner_radius=0.05),
                                    dict(poisson_ratio=0.6), dict(density=float('nan'))])
def test_bad_discs_are_refused(kwargs):
    with pytest.raises(ValueError):
        Disc(**kwargs)
