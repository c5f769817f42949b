"""Axisymmetric FE wheel modes against exact theory: thin annulus (Kirchhoff, Bessel
modes), the paper's disc (Table 1, independent 3-D figures in NOTES.md), thin rings."""
import numpy as np
import pytest

from squeal_ros.model import disc as disc_mod
from squeal_ros.model.wheel_fe import Material, assemble, solve_harmonic
from squeal_ros.model.wheel_mesh import mesh_polygon, rectangle_mesh
from squeal_ros.model.wheel_modes import solve_converged
from squeal_ros.model.wheel_section import load_section, parse_section
from squeal_ros.params import ParameterError

STEEL = Material(2.1e11, 7850.0, 0.3)
A, B, D = 0.38, 0.1, 0.004            # thin annulus of the issue


def _clamped(mesh):
    return np.flatnonzero(np.repeat(mesh.nodes[:, 0] <= mesh.nodes[:, 0].min() + 1e-12, 3))


@pytest.fixture(scope='module')
def annulus():
    """FE (m, 1) modes, m = 0..5, of the thin annulus clamped at the bore (2 layers)."""
    mesh = rectangle_mesh(B, A, -D / 2, D / 2, 140, 2)
    asm = assemble(mesh, STEEL)
    contact = int(np.argmin(np.linalg.norm(mesh.nodes - [A, 0.0], axis=1)))
    out = {}
    for m in range(6):
        hm = solve_harmonic(asm, m, _clamped(mesh), 300.0)
        k = int(np.flatnonzero(hm.energy[:, 2] > 0.9)[0])       # lowest axial mode
        out[m] = (hm.frequency_hz[k], hm.shapes[3 * contact + 2, k])
    return out


def test_thin_annulus_against_bessel_frequencies_and_rim_mobility(annulus):
    disc = disc_mod.Disc(A, B, D, STEEL.youngs_modulus, STEEL.density, STEEL.poisson_ratio)
    for m in range(6):
        md = disc_mod.disc_modes(disc, [(m, 1)])[0]
        f_fe, phi_z = annulus[m]
        assert f_fe == pytest.approx(md.frequency_hz, rel=3e-3), m
        g_fe = 1j * phi_z ** 2 / (2 * np.pi * f_fe)
        g_b = disc_mod.green_amplitude(disc, md, A, 0.0, A, 0.0, 'point_mobility')
        assert abs(g_fe / g_b - 1) < 0.01, (m, g_fe, g_b)


def test_mesh_convergence_rate_on_thin_free_annulus():
    """P2 elements: eigenvalue error ~ h^4 asymptotically (h^2 for linear elements);
    three meshes h, h/2, h/4 give the observed order log2(Δ1/Δ2)."""
    lam = []
    for nz in (1, 2, 4):
        mesh = rectangle_mesh(B, A, -D / 2, D / 2, 70 * nz, nz)
        hm = solve_harmonic(assemble(mesh, STEEL), 2, np.zeros(0, int), 40.0)
        lam.append(hm.frequency_hz[0] ** 2)
    order = np.log2((lam[0] - lam[1]) / (lam[1] - lam[2]))
    assert lam[0] > lam[1] > lam[2]             # a conforming discretisation is stiff
    assert 2.5 < order < 4.5, order


def _torsion_exact_hz(a, b, E, rho, nu, f_hi):
    """Lowest m = 0 torsional mode of a clamped-bore annulus, u_θ = J1(kr) + C Y1(kr):
    U(b) = 0 and the free rim τ_rθ = G (U' - U/r) = -G k (J2 + C Y2)(ka) = 0 (exact 3-D)."""
    from scipy import optimize, special
    c_s = np.sqrt(E / (2 * (1 + nu)) / rho)

    def det(k):
        return special.jv(1, k * b) * special.yv(2, k * a) \
            - special.yv(1, k * b) * special.jv(2, k * a)
    ks = np.linspace(1.0, 2 * np.pi * f_hi / c_s, 3000)
    vals = det(ks)
    i = int(np.flatnonzero(np.sign(vals[:-1]) != np.sign(vals[1:]))[0])
    return optimize.brentq(det, ks[i], ks[i + 1]) * c_s / (2 * np.pi)


def test_mesh_convergence_rate_against_exact_torsion_of_thin_annulus():
    """The torsional mode is smooth and exact: the eigenvalue error of quadratic
    elements falls as h^4 (measured 3.5 then 3.9 for h, h/2, h/4)."""
    f_ex = _torsion_exact_hz(A, B, STEEL.youngs_modulus, STEEL.density,
                             STEEL.poisson_ratio, 2000.0)
    err = []
    for nr in (4, 8, 16):
        mesh = rectangle_mesh(B, A, -D / 2, D / 2, nr, 1)
        hm = solve_harmonic(assemble(mesh, STEEL), 0, _clamped(mesh), 1.2 * f_ex)
        f = hm.frequency_hz[np.argmax(hm.energy[:, 1])]
        err.append(f * f / f_ex ** 2 - 1)
    assert err[0] > err[1] > err[2] > 0          # conforming: from above
    order = np.log2(err[1] / err[2])
    assert 3.6 < order < 4.4, (err, order)


TABLE1_F = {0: 3020.0, 1: 2922.0, 2: 3655.0, 3: 6482.0, 4: 10980.0}
#: independent axisymmetric 3-D FE, (m, 1), m = 0..4 (NOTES.md, "The disc in 3-D")
NOTES_3D = {0: 2988.5, 1: 2860.5, 2: 3539.1, 3: 6299.4, 4: 10618.2}


@pytest.fixture(scope='module')
def paper_disc():
    sec = load_section('config/wheels/paper_disc.yaml')
    return solve_converged(sec, 4, 12000.0)


def test_paper_disc_against_table1_and_independent_3d(paper_disc):
    firsts = {}
    for md in paper_disc.modes:
        if md.family == 'axial' and md.order == 1:
            firsts[md.m] = md.frequency_hz
    assert sorted(firsts) == [0, 1, 2, 3, 4]
    for m, f in firsts.items():
        gap = 1 - f / TABLE1_F[m]
        # Kirchhoff (Table 1) is stiff: shear and rotary inertia lower the 3-D values by
        # 1-4 % here (d/a = 0.079)
        assert 0.005 < gap < 0.05, (m, gap)
        assert f == pytest.approx(NOTES_3D[m], rel=5e-4), m
    assert paper_disc.refinement['converged']
    tors = [md for md in paper_disc.modes if md.family == 'torsional']
    assert tors and tors[0].energy_fractions[1] > 0.999


def test_paper_disc_torsional_mode_exact(paper_disc):
    """m = 0 torsion is an exact 3-D solution (NOTES.md: 10565.2 Hz)."""
    f_exact = _torsion_exact_hz(0.038, 0.010, 2.0e11, 8000.0, 0.3, 12000.0)
    f = [md.frequency_hz for md in paper_disc.modes if md.family == 'torsional'][0]
    assert f == pytest.approx(f_exact, rel=1e-4)


@pytest.mark.parametrize('plane', ['in', 'out'])
def test_thin_free_ring(plane):
    E, rho, nu = STEEL.youngs_modulus, STEEL.density, STEEL.poisson_ratio
    R, h = 0.5, 0.01
    mesh = rectangle_mesh(R - h / 2, R + h / 2, -h / 2, h / 2, 2, 2)
    asm = assemble(mesh, STEEL)
    I_a, area, G = h ** 4 / 12, h * h, E / (2 * (1 + nu))
    J = 0.1406 * h ** 4                 # St-Venant torsion constant of a square section
    for m in range(2, 6):
        hm = solve_harmonic(asm, m, np.zeros(0, int), 300.0)      # rigid modes dropped
        base = E * I_a / (rho * area * R ** 4) * m * m * (m * m - 1) ** 2
        if plane == 'in':
            f_th = np.sqrt(base / (m * m + 1)) / (2 * np.pi)
            sel = hm.energy[:, 2] < 0.5
        else:
            f_th = np.sqrt(base / (m * m + E * I_a / (G * J))) / (2 * np.pi)
            sel = hm.energy[:, 2] > 0.5
        f = hm.frequency_hz[sel][0]
        assert f == pytest.approx(f_th, rel=0.01), (plane, m, f, f_th)
        assert np.all(hm.frequency_hz > 1.0)


def test_free_ring_rigid_body_modes_dropped():
    mesh = rectangle_mesh(0.495, 0.505, -0.005, 0.005, 2, 2)
    asm = assemble(mesh, STEEL)
    for m in (0, 1):
        hm = solve_harmonic(asm, m, np.zeros(0, int), 2000.0)
        assert np.all(hm.frequency_hz > 10.0), (m, hm.frequency_hz)


def test_graded_mesh_is_finer_at_reentrant_corners():
    poly = np.array([[0.1, 0], [0.2, 0], [0.2, 0.1], [0.15, 0.1], [0.15, 0.02], [0.1, 0.02]])
    mesh = mesh_polygon(poly, 0.01)
    corner = np.array([0.15, 0.02])
    d = np.linalg.norm(mesh.nodes - corner, axis=1)
    assert np.sum(d < 0.004) > 3 * np.sum(np.linalg.norm(mesh.nodes - [0.19, 0.09], axis=1)
                                           < 0.004)
    p = mesh.nodes[mesh.elements[:, :3]]
    u, v = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    area = 0.5 * np.sum(u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0])
    assert area == pytest.approx(0.1 * 0.02 + 0.05 * 0.08, rel=1e-9)


GOOD = {'profile': [[0.1, -0.01], [0.4, -0.01], [0.4, 0.01], [0.1, 0.01]], 'support': 'bore',
        'material': {'youngs_modulus': 2.1e11, 'density': 7850.0, 'poisson_ratio': 0.3},
        'contact': {'radius': 0.4, 'z': 0.0}}


@pytest.mark.parametrize('change, words', [
    ({'profile': [[0.1, -0.01], [0.4, 0.01], [0.4, -0.01], [0.1, 0.01]]}, 'crosses segment'),
    ({'profile': [[0.0, -0.01], [0.4, -0.01], [0.4, 0.01], [0.1, 0.01]]}, 'profile[0]'),
    ({'contact': {'radius': 0.3, 'z': 0.0}}, 'not on the outline'),
    ({'profile': [[0.1, 0.0], [0.4, -0.01], [0.4, 0.01]]}, 'bore needs a segment'),
    ({'profile': [[0.1, -0.01], [0.1, 0.01], [0.4, 0.01], [0.4, -0.01]]}, 'clockwise'),
    ({'support': 'axle'}, 'wheel.support'),
    ({'material': {'youngs_modulus': -1, 'density': 7850.0, 'poisson_ratio': 0.3}},
     'youngs_modulus'),
])
def test_bad_wheel_files_refused_in_one_line(change, words):
    data = {'wheel': {**GOOD, **change}}
    with pytest.raises(ParameterError) as err:
        parse_section(data, 'w.yaml')
    text = str(err.value)
    assert '\n' not in text and words in text and 'w.yaml' in text
    parse_section({'wheel': GOOD}, 'w.yaml')          # the unchanged file is fine


def test_free_wheel_drops_rigid_body_modes_through_the_refinement():
    import yaml
    data = yaml.safe_load(open('config/wheels/paper_disc.yaml'))
    data['wheel']['support'] = 'free'
    sec = parse_section(data, 'free_disc.yaml')
    wm = solve_converged(sec, 2, 8000.0)
    assert wm.refinement['converged']
    assert wm.modes and all(md.frequency_hz > 100.0 for md in wm.modes)
    assert not any(md.axle_coupled for md in wm.modes)
    # a free annulus has no m = 0, 1 bending mode below its m = 2 one (no clamp)
    first = {md.m: md.frequency_hz for md in sorted(wm.modes, key=lambda x: -x.frequency_hz)
             if md.family == 'axial'}
    assert first[2] < first.get(0, np.inf) and first[2] < first.get(1, np.inf)
