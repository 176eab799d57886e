"""Mean-field model of the slit wall's slip in collision-dominated SRD (no engine involved).

    python studies/viscosity_wall_slip_model.py [Ly ...]

In the limit of a short mean free path (λ = h sqrt(kT/m) ≪ a) and many particles per cell,
SRD moves momentum only by its collisions: per step the mean velocity of a particle at y
relaxes towards the mean of its cell, u ← u + k (u_cell − u), k = 2(1 − cos α)/3, and the
random grid shift averages this over the cell's position. In the bulk this is a diffusion
with ν = k/(12 h), i.e. η_col = n (1 − cos α)/(18 h) of Kikuchi et al. with f → N_c.

At a wall the engine (as Lamura et al. 2001, and the paper) fills the wall part of each cut
cell with ghost particles of zero mean velocity. A no-slip wall would need the fluid's
velocity continued antisymmetrically into the wall (u(−y) = −u(y)); zero is larger than
that, so the cut cells pull the fluid next to the wall back less than a no-slip wall would,
and the fluid slips. This script solves the model's steady Poiseuille flow on a fine grid
(M points per cell, M grid shifts), bins it one cell wide like the engine, fits the same
bin-averaged parabola as analysis.viscosity and prints the wall velocity relative to the
maximum and the slip length b = v_wall / |v'(wall)|. It also shows the opposite choice
(cut cells forced to the wall's velocity), which overshoots to a negative slip.

Result (M = 24): slip length b = 0.259, 0.246, 0.237 a for Ly = 6, 10, 20, i.e. a wall
velocity of 14.7 %, 9.0 %, 4.5 % of v_max; the viscosity from the parabola's curvature is
0.9 %, 0.3 %, 0.05 % off. The engine measures b ≈ 0.2 a (docs/records/validation_fluid.md).
"""

import sys

import numpy as np

POINTS_PER_CELL = 24


def steady_profile(ly, ghost_rule="zero", m=POINTS_PER_CELL):
    """Steady u(y) of g + k (u_cell − u) = 0 (units g/k = 1) on m points per cell."""
    n = ly * m

    def relaxation(u):
        # ext[k] is at y = (k − m + 0.5)/m: one cell of wall on either side, velocity 0
        ext = np.concatenate([np.zeros(m), u, np.zeros(m)])
        out = np.zeros(n)
        for shift in range(m):  # grid shifts s = shift/m
            for layer in range(ly + 1):  # layer j covers [j − 1 + s, j + s)
                k0 = (layer - 1) * m + shift + m
                cut = k0 < m or k0 + m > n + m
                mean = 0.0 if (cut and ghost_rule == "cell at rest") else ext[k0:k0 + m].mean()
                lo, hi = max(k0 - m, 0), min(k0, n)
                out[lo:hi] += mean - u[lo:hi]
        return out / m

    operator = np.column_stack([relaxation(e) for e in np.eye(n)])
    return np.linalg.solve(operator, -np.ones(n))


def fitted_slip(ly, ghost_rule="zero"):
    u = steady_profile(ly, ghost_rule)
    bins = u.reshape(ly, -1).mean(axis=1)
    lo = np.arange(ly, dtype=float)
    basis = np.column_stack([np.ones(ly), lo + 0.5, (lo + 0.5) ** 2 + 1.0 / 12.0])
    a, b, c = np.linalg.lstsq(basis, bins, rcond=None)[0]
    v_max = a - b * b / (4.0 * c)
    slip_length = a / b  # v(0) / v'(0)
    return a / v_max, slip_length, c / -6.0  # no-slip bulk theory: c = −6 in these units


if __name__ == "__main__":
    sizes = [int(arg) for arg in sys.argv[1:]] or [10, 20]
    for rule in ("zero", "cell at rest"):
        for ly in sizes:
            slip, length, curvature = fitted_slip(ly, rule)
            print(f"ghosts: {rule:12s} Ly = {ly:3d}: wall velocity / v_max = {100 * slip:+.2f} %, "
                  f"slip length = {length:+.3f} a, curvature / bulk theory = {curvature:.4f}")
