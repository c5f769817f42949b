"""Per-sample loops of the iteration (eqs 4.5-4.6): a numba kernel and its plain oracle.

Both loops run the same recurrence, in the same operation order, on the state
J_mn = e^{-iψ_mn t} I_mn(t) (eq 4.5 multiplied by e^{-iψ_mn t}, which keeps the
numbers bounded for long runs), held as real and imaginary parts:

    v_k      = Σ Re(c_mn J_mn,k),               c_mn = -iψ_mn g_mn            (4.6)
    F_k      = F(v_k; V_k) + u_k                (friction + control force)
    J_mn,k+1 = a_mn J_mn,k + b_mn F_k,          a = e^{-iψΔt}, b = (1 - e^{-iψΔt})/(iψ)  (4.5)

The velocity sum of the next sample is accumulated while the modes are updated
(one pass over the modes per sample).  Each loop returns the number of samples
done; it stops early, before sample k, when |v_k| exceeds ``v_limit`` or is not
finite (the caller applies the divergence policy).

Arguments: Jr, Ji (state, updated in place), ar, ai, br, bi, cr, ci (coefficients,
length N), co_r, co_i (observer coefficients, shape (P, N)), law, p (friction law
id and coefficients), V, u (per-sample crabbing speed and control force),
v_out, F_out, vobs_out (outputs), v_limit.
"""
from __future__ import annotations

import numba

from .friction import friction_force

_friction_jit = numba.njit(cache=True)(friction_force)


def advance_reference(Jr, Ji, ar, ai, br, bi, cr, ci, co_r, co_i, law, p, V, u,
                      v_out, F_out, vobs_out, v_limit):
    """Plain-Python oracle of :func:`advance_fast` (same arguments, same results)."""
    N, P = len(Jr), co_r.shape[0]
    jr, ji = [float(x) for x in Jr], [float(x) for x in Ji]
    ar, ai, br, bi = ([float(x) for x in y] for y in (ar, ai, br, bi))
    cr, ci = [float(x) for x in cr], [float(x) for x in ci]
    orr, oii = co_r.tolist(), co_i.tolist()
    pl = [float(x) for x in p]
    s = 0.0
    for j in range(N):
        s += cr[j] * jr[j] - ci[j] * ji[j]
    done = len(v_out)
    for k in range(len(v_out)):
        if not abs(s) <= v_limit:
            done = k
            break
        for q in range(P):
            so = 0.0
            for j in range(N):
                so += orr[q][j] * jr[j] - oii[q][j] * ji[j]
            vobs_out[q, k] = so
        f = friction_force(law, s, float(V[k]), pl) + float(u[k])
        v_out[k] = s
        F_out[k] = f
        s = 0.0
        for j in range(N):
            xr = ar[j] * jr[j] - ai[j] * ji[j] + br[j] * f
            xi = ai[j] * jr[j] + ar[j] * ji[j] + bi[j] * f
            jr[j] = xr
            ji[j] = xi
            s += cr[j] * xr - ci[j] * xi
    Jr[:] = jr
    Ji[:] = ji
    return done


@numba.njit(cache=True)
def advance_fast(Jr, Ji, ar, ai, br, bi, cr, ci, co_r, co_i, law, p, V, u,
                 v_out, F_out, vobs_out, v_limit):
    """Compiled per-sample loop; updates Jr, Ji in place; returns samples done."""
    N, P = Jr.shape[0], co_r.shape[0]
    s = 0.0
    for j in range(N):
        s += cr[j] * Jr[j] - ci[j] * Ji[j]
    for k in range(v_out.shape[0]):
        if not abs(s) <= v_limit:
            return k
        for q in range(P):
            so = 0.0
            for j in range(N):
                so += co_r[q, j] * Jr[j] - co_i[q, j] * Ji[j]
            vobs_out[q, k] = so
        f = _friction_jit(law, s, V[k], p) + u[k]
        v_out[k] = s
        F_out[k] = f
        s = 0.0
        for j in range(N):
            xr = ar[j] * Jr[j] - ai[j] * Ji[j] + br[j] * f
            xi = ai[j] * Jr[j] + ar[j] * Ji[j] + bi[j] * f
            Jr[j] = xr
            Ji[j] = xi
            s += cr[j] * xr - ci[j] * xi
    return v_out.shape[0]


KERNELS = {'fast': advance_fast, 'reference': advance_reference}
