"""Creep coefficients of the wheel-rail contact (Kalker) and Polach's stress gradient ε.

Kalker's linear theory of rolling contact gives the creep forces at small creepage
as F_x = -G a b c11 s_x, F_y = -G a b c22 s_y (plus spin terms) with the
dimensionless coefficients c11, c22, c23 tabulated against the ellipse ratio a/b and
Poisson's ratio (J. J. Kalker, *On the rolling contact of two elastic bodies in the
presence of dry friction*, thesis, Delft 1967; *Three-dimensional elastic bodies
in rolling contact*, Kluwer 1990).  The tables could not be read here, so c11 and
c22 are parameters the user gives (``contact.kalker_c11``, ``contact.kalker_c22``),
read from those tables at the ratio a/b that :func:`squeal_ros.model.hertz.ellipse`
gives (``squeal assess`` prints it).

Polach's gradient of the tangential stress in the adhesion area is (Polach,
Vehicle System Dynamics 33 suppl., 1999, 728-739, in the form of the public port
of its code by L. Baruffaldi; Open Rails ``Axle.cs``, ``PolachCalculator``, writes
the same)

    ε = G π a b c_jj s/(4 Q μ),   c_jj = √((c11 s_x/s)² + (c22 s_y/s)²),

so that ε is built on Kalker's c11 and c22 (not on Polach's proportionality
coefficient C of the tangential contact stiffness): c_jj s = √((c11 s_x)² + (c22 s_y)²).
The law itself (the friction coefficient falling with the slip velocity, the
reduction factors k_A, k_S) is :mod:`squeal_ros.model.friction` (``polach``).
Spin is not modelled.
"""
from __future__ import annotations

import math

from squeal_ros.params import ParameterError

from .hertz import HertzContact, wheel_rail_ellipse


#: the parameter each ``polach`` coefficient is read from, by slot name (K is derived)
POLACH_PARAMS = {'Q': 'friction.normal_load', 'U': 'friction.rolling_speed',
                 'mu0': 'friction.polach_mu0', 'A': 'friction.polach_ratio_a',
                 'B': 'friction.polach_decay_b', 'k_A': 'friction.polach_k_a',
                 'k_S': 'friction.polach_k_s', 'c11': 'contact.kalker_c11',
                 'c22': 'contact.kalker_c22', 's_x': 'friction.longitudinal_creepage'}


def shear_modulus(youngs_modulus: float, poisson_ratio: float) -> float:
    """G = E/(2 (1 + ν)) [Pa]."""
    return youngs_modulus / (2.0 * (1.0 + poisson_ratio))


def stiffness_factor(contact: HertzContact, shear: float) -> float:
    """K = G π a b/4 [N]: ε = K c_jj s/(Q μ)."""
    return shear * math.pi * contact.a * contact.b / 4.0


def contact_from_params(values) -> HertzContact:
    """The Hertz ellipse of the ``contact.*`` parameters under ``friction.normal_load``."""
    return wheel_rail_ellipse(values['friction.normal_load'], values['contact.rolling_radius'],
                              values['contact.wheel_transverse_radius'],
                              values['contact.rail_head_radius'],
                              values['contact.youngs_modulus'], values['contact.poisson_ratio'])


def polach_coefficients(values) -> dict[str, float]:
    """The coefficients of the ``polach`` law by slot name
    (:data:`~squeal_ros.model.friction.POLACH_P`, read by
    :func:`~squeal_ros.model.friction.friction_force`).

    Q, U, μ0, A, B, k_A, k_S, K, c11, c22, s_x from ``friction.*`` and ``contact.*``
    (K = G π a b/4 from the Hertz ellipse, :func:`stiffness_factor`).

    Raises
    ------
    ParameterError
        For a parameter the law needs that is not set.
    """
    for name in ('friction.polach_mu0', 'friction.polach_decay_b', 'friction.polach_k_a',
                 'friction.polach_k_s', 'contact.kalker_c11', 'contact.kalker_c22'):
        if not values[name] > 0:
            raise ParameterError(name, f'{values[name]:g} is not set; allowed: > 0 (needed for '
                                 'friction.law polach; docs/railway.md says where the values '
                                 'are published)')
    contact = contact_from_params(values)
    K = stiffness_factor(contact, shear_modulus(values['contact.youngs_modulus'],
                                                values['contact.poisson_ratio']))
    coeffs = {slot: values[param] for slot, param in POLACH_PARAMS.items()}
    coeffs['K'] = K
    return coeffs
