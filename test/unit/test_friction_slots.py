"""Friction coefficients by name: packing (parameters -> slots) and reading (the laws)
go through one slot table per law, so they cannot drift apart."""
import math

import numpy as np
import pytest

from squeal_ros.model import friction as fr
from squeal_ros.model.creep import contact_from_params, shear_modulus, stiffness_factor
from squeal_ros.model.kernel import _friction_jit
from squeal_ros.model.kernel_hold import _slope_jit
from squeal_ros.model.slots import pack, slots
from squeal_ros.params import defaults

# which parameter each named coefficient is, as the module docstring of friction.py states
EXPECTED = {
    'linear': {'f0': 'friction.f0', 'gamma': 'friction.gamma'},
    'stick_slip': {'f0': 'friction.f0', 'gamma': 'friction.gamma',
                   'stick_slope': 'friction.stick_slope', 'delta_v': 'friction.delta_v'},
    'coulomb': {'f0': 'friction.f0', 'v_reg': 'friction.regularisation_speed'},
    'bowed_string': {'normal_load': 'friction.normal_load', 'mu_s': 'friction.mu_static',
                     'mu_d': 'friction.mu_dynamic', 'v0': 'friction.reference_speed',
                     'stick_slope': 'friction.stick_slope'},
    'creep_curve': {'normal_load': 'friction.normal_load', 'U': 'friction.rolling_speed',
                    'mu_s': 'friction.mu_static', 'mu_k': 'friction.mu_dynamic',
                    'xi_sat': 'friction.saturation_creepage',
                    'xi_f': 'friction.falling_creepage'},
    'polach': {'Q': 'friction.normal_load', 'U': 'friction.rolling_speed',
               'mu0': 'friction.polach_mu0', 'A': 'friction.polach_ratio_a',
               'B': 'friction.polach_decay_b', 'k_A': 'friction.polach_k_a',
               'k_S': 'friction.polach_k_s', 'c11': 'contact.kalker_c11',
               'c22': 'contact.kalker_c22', 's_x': 'friction.longitudinal_creepage'},
}


def distinct(name):
    """Defaults with every parameter of law ``name`` set to its own value (all differ)."""
    values = defaults()
    values.update({'friction.law': name, 'contact.rolling_radius': 0.33,    # a wheel: polach
                   'contact.rail_head_radius': 0.3})
    for i, param in enumerate(sorted(set(EXPECTED[name].values()))):
        values[param] = 0.1 + 0.37 * (i + 1)
    return values


@pytest.mark.parametrize('name', sorted(EXPECTED))
def test_each_slot_reads_back_the_parameter_it_names(name):
    values = distinct(name)
    law = fr.law_from_params(values)
    p = law.packed()
    table = fr.COEFF_SLOTS[name]
    assert len(p) == fr.N_COEFFS >= len(table)
    assert set(table._fields) - set(EXPECTED[name]) <= {'K'}     # K: derived (polach)
    for slot, param in EXPECTED[name].items():
        assert p[getattr(table, slot)] == values[param], slot
        assert law.coefficient(slot) == values[param], slot
    assert not np.any(p[len(table):])                             # unused slots are zero
    if name == 'polach':
        K = stiffness_factor(contact_from_params(values),
                             shear_modulus(values['contact.youngs_modulus'],
                                           values['contact.poisson_ratio']))
        assert p[table.K] == K


def test_continuous_stick_band_is_marked_in_its_slot():
    values = defaults()
    values.update({'friction.law': 'stick_slip', 'friction.delta_v': 0.0})
    law = fr.law_from_params(values)
    assert law.coefficient('delta_v') < 0 and law.packed()[fr.STICK_SLIP_P.delta_v] < 0
    assert law.coefficient('stick_slope') == values['friction.stick_slope']


def _laws_read_by_name(name, c, v, V):
    """F(v; V) written from the law's formula with its coefficients by name."""
    if name == 'linear':
        return c['f0'] + c['gamma'] * v
    if name == 'stick_slip':           # eq 5.2 as printed (explicit ΔV)
        if v < V - c['delta_v']:
            return c['f0'] + c['gamma'] * v
        if v > V + c['delta_v']:
            return -c['f0'] + c['gamma'] * (v - 2 * V)
        return c['stick_slope'] * (v - V)
    if name == 'coulomb':
        return c['f0'] * math.tanh((V - v) / c['v_reg'])
    if name == 'bowed_string':
        slip = c['normal_load'] * (c['mu_d'] + (c['mu_s'] - c['mu_d']) * c['v0']
                                   / (c['v0'] + abs(v - V)))
        stick = c['stick_slope'] * (v - V)
        return stick if abs(stick) < slip else math.copysign(slip, V - v)
    if name == 'creep_curve':
        xi = (V - v) / c['U']
        x = abs(xi) / c['xi_sat']
        mu = (c['mu_s'] * x * (2 - x) if x < 1 else
              c['mu_k'] + (c['mu_s'] - c['mu_k']) * math.exp(-(abs(xi) - c['xi_sat']) / c['xi_f']))
        return math.copysign(c['normal_load'] * mu, xi)
    sy = (V - v) / c['U']                # polach, as the module docstring writes it
    s = math.hypot(c['s_x'], sy)
    mu = c['mu0'] * ((1 - c['A']) * math.exp(-c['B'] * c['U'] * s) + c['A'])
    eps = c['K'] * math.hypot(c['c11'] * c['s_x'], c['c22'] * sy) / (c['Q'] * mu)
    F = 2 * c['Q'] * mu / math.pi * (c['k_A'] * eps / (1 + (c['k_A'] * eps) ** 2)
                                     + math.atan(c['k_S'] * eps))
    return F * sy / s


# distinct coefficients by name, chosen so that the velocities below reach every branch
NAMED = {
    'linear': {'f0': 1.3, 'gamma': 170.0},
    'stick_slip': {'f0': 1.3, 'gamma': 170.0, 'stick_slope': -900.0, 'delta_v': 2e-3},
    'coulomb': {'f0': 1.3, 'v_reg': 4e-3},
    'bowed_string': {'normal_load': 7.0, 'mu_s': 0.6, 'mu_d': 0.25, 'v0': 3e-3,
                     'stick_slope': -2000.0},
    'creep_curve': {'normal_load': 7.0, 'U': 2.5, 'mu_s': 0.6, 'mu_k': 0.25, 'xi_sat': 2e-3,
                    'xi_f': 5e-3},
    'polach': {'Q': 5e4, 'U': 2.5, 'mu0': 0.4, 'A': 0.3, 'B': 0.6, 'k_A': 0.9, 'k_S': 0.35,
               'K': 3e6, 'c11': 4.1, 'c22': 3.6, 's_x': 1e-3},
}


@pytest.mark.parametrize('name', sorted(NAMED))
def test_laws_read_each_coefficient_by_its_name(name):
    law = fr.FrictionLaw.named(name, NAMED[name])
    p, lid, V = law.packed(), law.law_id, 0.01
    for v in np.linspace(-0.03, 0.05, 41):
        want = _laws_read_by_name(name, NAMED[name], float(v), V)
        got = fr.friction_force(lid, float(v), V, p)
        assert got == pytest.approx(want, rel=1e-12, abs=1e-12), v
        assert _friction_jit(lid, float(v), V, p) == got                  # fast path: same
        assert _slope_jit(lid, float(v), V, p) == fr.friction_slope(lid, float(v), V, p)


def test_named_refuses_missing_and_unknown_coefficients():
    with pytest.raises(ValueError, match=r"missing \['v_reg'\], unknown \['vreg'\]"):
        fr.FrictionLaw.named('coulomb', {'f0': 1.0, 'vreg': 1e-3})
    table = slots('T', ('a', 'b', 'c'))
    assert (table.a, table.b, table.c) == (0, 1, 2)
    assert pack(table, {'c': 3.0, 'a': 1.0, 'b': 2.0}, 5).tolist() == [1.0, 2.0, 3.0, 0, 0]
    with pytest.raises(ValueError, match=r"missing \['b'\]"):
        pack(table, {'a': 1.0, 'c': 3.0})
