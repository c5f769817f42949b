"""Deformed cross-sections of a wheel's FE modes (``squeal wheel-modes --plot``)."""
from __future__ import annotations

import numpy as np

_COMPONENT = {'radial': 0, 'circumferential': 1, 'torsional': 1, 'axial': 2}
#: panels of one figure at most (4 rows of 6)
MAX_PLOT_MODES = 24


def plot_wheel_modes(wm, path: str, *, title: str = '', max_modes: int | None = None) -> int:
    """One panel per mode (lowest ``max_modes`` by frequency, default
    :data:`MAX_PLOT_MODES`): the undeformed outline in grey, the section displaced by
    (U_r, U_z) and coloured by the dominant component (U_θ for circumferential and
    torsional modes, which move out of the section plane).  Returns the number drawn."""
    max_modes = MAX_PLOT_MODES if max_modes is None else max_modes
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.tri import Triangulation
    modes = sorted(range(len(wm.modes)), key=lambda k: wm.modes[k].frequency_hz)[:max_modes]
    cols = min(6, max(1, len(modes)))
    rows = max(1, -(-len(modes) // cols))
    fig = Figure(figsize=(2.6 * cols, 2.9 * rows + 0.4), layout='constrained')
    FigureCanvasAgg(fig)
    nodes, tri = wm.mesh.nodes, wm.mesh.elements[:, :3]
    el = wm.mesh.elements
    edges = np.concatenate([el[:, [0, 1]], el[:, [1, 2]], el[:, [2, 0]]])
    key = np.sort(edges, axis=1)
    _, inv, cnt = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    bnd = edges[cnt[inv.ravel()] == 1]
    size = float(np.max(np.ptp(nodes, axis=0)))
    for i, k in enumerate(modes):
        md = wm.modes[k]
        ax = fig.add_subplot(rows, cols, i + 1)
        u = wm.shapes[:, k].reshape(-1, 3)
        scale = 0.12 * size / max(float(np.max(np.abs(u))), 1e-300)
        moved = nodes + scale * u[:, [0, 2]]
        c = u[:, _COMPONENT[md.family]]
        for a, b in bnd:
            ax.plot(nodes[[a, b], 0] * 1e3, nodes[[a, b], 1] * 1e3, color='0.75', lw=0.6)
        ax.tripcolor(Triangulation(moved[:, 0] * 1e3, moved[:, 1] * 1e3, tri), c,
                     cmap='coolwarm', shading='gouraud', vmin=-np.max(np.abs(c)),
                     vmax=np.max(np.abs(c)))
        ax.set_aspect('equal')
        circ = '' if md.nodal_circles is None else f', {md.nodal_circles} nc'
        ax.set_title(f'{md.family} m={md.m} #{md.order}{circ}\n{md.frequency_hz:.0f} Hz',
                     fontsize=8)
        ax.tick_params(labelsize=6)
        if i % cols == 0:
            ax.set_ylabel('z [mm]', fontsize=7)
        if i >= (rows - 1) * cols:
            ax.set_xlabel('r [mm]', fontsize=7)
    fig.suptitle(f'{title}: deformed cross-sections (colour: dominant component)',
                 fontsize=9)
    fig.savefig(path, dpi=110)
    return len(modes)
