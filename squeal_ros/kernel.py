"""Per-sample loops of the iteration (eqs 4.5-4.6): a numba kernel and its plain oracle.

Both loops run the same recurrence, in the same operation order, on the state
J_mn = e^{-iψ_mn t} I_mn(t) (eq 4.5 multiplied by e^{-iψ_mn t}, which keeps the
numbers bounded for long runs):

    v_k     = Σ Re(c_mn J_mn,k),                  c_mn = -iψ_mn g_mn      (4.6)
    F_k     = F(v_k; V_k) + u_k                                          (friction + control)
    J_mn,k+1 = a_mn J_mn,k + b_mn F_k,            a = e^{-iψΔt}, b = (1 - e^{-iψΔt})/(iψ)  (4.5)

Each returns the number of samples done; it stops early, before sample k, when
|v_k| exceeds ``v_limit`` or is not finite (the caller applies the divergence
policy).
"""
from __future__ import annotations

import numba
import numpy as np

from .friction import friction_force

_friction_jit = numba.njit(cache=True)(friction_force)


def advance_reference(J, a, b, c, c_obs, law, p, V, u, v_out, F_out, vobs_out, v_limit):
    """Plain-Python oracle of :func:`advance_fast` (same arguments, same results)."""
    N = J.shape[0]
    P = c_obs.shape[0]
    Jl = [complex(x) for x in J]
    al, bl, cl = [complex(x) for x in a], [complex(x) for x in b], [complex(x) for x in c]
    col = [[complex(x) for x in row] for row in c_obs]
    pl = [float(x) for x in p]
    done = len(v_out)
    for k in range(len(v_out)):
        s = 0.0
        for j in range(N):
            s += cl[j].real * Jl[j].real - cl[j].imag * Jl[j].imag
        if not abs(s) <= v_limit:
            done = k
            break
        for q in range(P):
            so = 0.0
            for j in range(N):
                so += col[q][j].real * Jl[j].real - col[q][j].imag * Jl[j].imag
            vobs_out[q, k] = so
        f = friction_force(law, s, float(V[k]), pl) + float(u[k])
        v_out[k] = s
        F_out[k] = f
        for j in range(N):
            Jl[j] = al[j] * Jl[j] + bl[j] * f
    J[:] = Jl
    return done


@numba.njit(cache=True)
def advance_fast(J, a, b, c, c_obs, law, p, V, u, v_out, F_out, vobs_out, v_limit):
    """Compiled per-sample loop; updates J in place; returns samples done."""
    N = J.shape[0]
    P = c_obs.shape[0]
    for k in range(v_out.shape[0]):
        s = 0.0
        for j in range(N):
            s += c[j].real * J[j].real - c[j].imag * J[j].imag
        if not abs(s) <= v_limit:
            return k
        for q in range(P):
            so = 0.0
            for j in range(N):
                so += c_obs[q, j].real * J[j].real - c_obs[q, j].imag * J[j].imag
            vobs_out[q, k] = so
        f = _friction_jit(law, s, V[k], p) + u[k]
        v_out[k] = s
        F_out[k] = f
        for j in range(N):
            J[j] = a[j] * J[j] + b[j] * f
    return v_out.shape[0]


KERNELS = {'fast': advance_fast, 'reference': advance_reference}
