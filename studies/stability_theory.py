"""Stability sweep 3: accuracy of analysis.theory as the spheroid becomes a sphere (e → 0) or a needle (e → 1).

For eccentricities log-spaced towards both ends, e = 1e-8 … 1 − 1e-8 (and the sphere), the
relative error of the double-precision theory against mpmath at high precision:

* swim speed U0, force dipole P and source doublet κ (Eqs. 29–31), the four friction
  coefficients ξ∥, ξ⊥, ξt∥, ξt⊥ (Eqs. 56–58): against the textbook closed forms, evaluated
  with enough digits to survive their e⁻⁴ cancellation (tests/test_theory_coefficients.py);
* the lab-frame flow field v at 9 points (3 directions × distances 1 + 1e-3, 2 and 100 times
  the surface point) for the source mode (B1 = 1, B2 = 0) and a puller (B1 = 1, B2 = 3):
  against the spheroidal-coordinate closed forms of tests/test_theory_mpmath.py. The field's
  error is divided by max(1, κ), κ its condition number with respect to the point, so that
  points where the field nearly vanishes (where rounding the point itself moves it) do not
  count as failures of the method (the same criterion as the test).

The shapes are bz = 1, bx = √(1 − e²) rounded once (from mpmath, so that 1 − e keeps its digits
near the needle); the reference uses the exact float shape, so e is the float shape's own
eccentricity. The smallest e > 0 a double resolves is that of bx = nextafter(1, 0), e ≈ 1.5e-8:
the targets below it use that shape.

    python studies/stability_theory.py              # sweep, CSV + figure (~1 min)
    python studies/stability_theory.py --plot-only

Writes results/stability/theory.csv and theory.png.
"""

import argparse
import math
import pathlib
import sys
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))  # the mpmath references live with their tests

import mpmath as mp  # noqa: E402

from analysis.theory import (  # noqa: E402
    flow_field,
    force_dipole,
    rotational_friction,
    source_doublet,
    swim_speed,
    translational_friction,
)
from test_theory_coefficients import closed_forms  # noqa: E402
from test_theory_mpmath import _precision, grid_points, reference_with_gradients  # noqa: E402
from studies import tables  # noqa: E402

OUT = ROOT / "results" / "stability"
LEVEL = 1e-10  # relative error taken as "degraded"
COEFFICIENTS = ("U0", "P", "kappa", "xi_par", "xi_perp", "xt_par", "xt_perp")
FIELD_MODES = ((1.0, 0.0), (1.0, 3.0))
SCALES = (1 + 1e-3, 2.0, 100.0)
POLAR_ANGLES = (0.3, math.pi / 2, 2.5)


def shape(e):
    """(bz, bx) as floats for a target eccentricity; bx from mpmath, so e → 1 keeps its digits."""
    bz = 1.0
    if e == 0.0:
        return bz, bz
    with mp.workdps(50):
        bx = float(mp.mpf(bz) * mp.sqrt(1 - mp.mpf(e) ** 2))
    return bz, min(bx, float(np.nextafter(bz, 0.0)))


def float_shape_eccentricity(bz, bx):
    with mp.workdps(50):
        return float(mp.sqrt((mp.mpf(bz) - bx) * (mp.mpf(bz) + bx)) / bz)


def relative(value, exact):
    exact = float(exact)
    return abs(float(value) - exact) / abs(exact)


def coefficient_errors(bz, bx, e):
    """Relative error of each closed-form coefficient (B1 = 0.05, B2 = −0.2, η = 17.8)."""
    # the closed forms cancel like e⁻⁴ (near the sphere) and lose digits like ln(1 − e) near the needle
    digits = 40 + int(-4 * math.log10(e)) if e > 0 else 40
    exact = closed_forms(bz, bx, 0.05, -0.2, 17.8, dps=digits) if e > 0 else None
    mine = dict(U0=swim_speed(bz, bx, 0.05), P=force_dipole(bz, bx, -0.2, 17.8), kappa=source_doublet(bz, bx, 0.05))
    mine["xi_par"], mine["xi_perp"] = rotational_friction(bz, bx, 17.8)
    mine["xt_par"], mine["xt_perp"] = translational_friction(bz, bx, 17.8)
    if exact is None:  # the sphere: Stokes' and Blake's values
        R, eta = bz, 17.8
        exact = dict(U0=2 * 0.05 / 3, P=-4 * math.pi * eta * -0.2 * R**2, kappa=0.05 * R**3 / 3,
                     xi=(8 * math.pi * eta * R**3,) * 2, xt=(6 * math.pi * eta * R,) * 2)
    ref = dict(U0=exact["U0"], P=exact["P"], kappa=exact["kappa"], xi_par=exact["xi"][0], xi_perp=exact["xi"][1],
               xt_par=exact["xt"][0], xt_perp=exact["xt"][1])
    return {k: relative(mine[k], ref[k]) for k in COEFFICIENTS}


def field_errors(bz, bx):
    """(worst err/max(1, κ), worst err where κ ≤ 10, worst κ) of the lab field over points and modes."""
    points = grid_points(bz, bx, SCALES, POLAR_ANGLES)
    units = {u: [reference_with_gradients(p, bz, bx, *u) for p in points] for u in ((1.0, 0.0), (0.0, 1.0))}
    worst_scaled, worst_good, worst_cond = 0.0, 0.0, 0.0
    for B1, B2 in FIELD_MODES:
        v_num = flow_field(points, bz, bx, B1, B2)
        for i, p in enumerate(points):
            r1, r2 = units[(1.0, 0.0)][i], units[(0.0, 1.0)][i]
            with mp.workdps(_precision(p, bz, bx) + 40):
                v = [B1 * a + B2 * b for a, b in zip(r1[0], r2[0])]
                jac = [[B1 * a + B2 * b for a, b in zip(ja, jb)] for ja, jb in zip(r1[2], r2[2])]
                size = mp.sqrt(sum(q * q for q in r1[4]))
                v_norm = mp.sqrt(sum(q * q for q in v))
                err = float(mp.sqrt(sum((mp.mpf(float(a)) - b) ** 2 for a, b in zip(v_num[i], v))) / v_norm)
                cond = float(mp.sqrt(sum(q * q for row in jac for q in row)) * size / v_norm)
            worst_scaled = max(worst_scaled, err / max(1.0, cond))
            worst_cond = max(worst_cond, cond)
            if cond <= 10:
                worst_good = max(worst_good, err)
    return worst_scaled, worst_good, worst_cond


def eccentricities(per_decade):
    """e → 0 and 1 − e → 0 log-spaced from 1e-8 to 0.5, and the sphere."""
    small = np.logspace(-8, math.log10(0.5), 8 * per_decade + 1)
    return [0.0] + list(small[1:]) + list(1.0 - small[::-1][1:])  # 1e-8 itself would round to the sphere


def sweep(per_decade):
    rows = []
    for target in eccentricities(per_decade):
        started = time.monotonic()
        bz, bx = shape(target)
        e = float_shape_eccentricity(bz, bx)
        row = dict(e_target=target, e=e, one_minus_e=1.0 - e if e < 0.5 else float(1 - mp.mpf(e)), bz=bz, bx=bx)
        row.update(coefficient_errors(bz, bx, e))
        row["field_scaled"], row["field_well_conditioned"], row["field_max_cond"] = field_errors(bz, bx)
        row["wall_s"] = round(time.monotonic() - started, 2)
        rows.append(row)
        worst = max(row[k] for k in COEFFICIENTS)
        print(f"e = {e:.3e} (1-e = {row['one_minus_e']:.3e}): worst coefficient error {worst:.2e}, "
              f"field err/max(1,cond) {row['field_scaled']:.2e}, cond<=10 {row['field_well_conditioned']:.2e}",
              flush=True)
    tables.write_rows(OUT / "theory.csv", rows)


def read_rows(data):
    return tables.read_rows(data / "theory.csv")


def crossings(rows, key):
    """The eccentricities (float shapes) where rows[key] reaches LEVEL; empty if nowhere."""
    return [r["e"] for r in rows if r[key] >= LEVEL]


def needle_fit(rows, key="field_scaled"):
    """The field's error near the needle grows like k/(1 − e) (the rounding of 1 − w, w ≈ e²
    near the surface, inside the reduced functions): k from the median of err·(1 − e) over
    1 − e < 1e-3, and the 1 − e where k/(1 − e) reaches LEVEL."""
    k = float(np.median([r[key] * r["one_minus_e"] for r in rows if r["one_minus_e"] < 1e-3]))
    return k, k / LEVEL


def analyse_and_plot(data):
    """The figure and the printed summary from the table in the folder `data`."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = [r for r in read_rows(data) if r["e"] > 0]
    sphere = [r for r in read_rows(data) if r["e"] == 0]
    keys = COEFFICIENTS + ("field_scaled",)
    labels = dict(U0="U0", P="P", kappa="κ", xi_par="ξ∥", xi_perp="ξ⊥", xt_par="ξt∥", xt_perp="ξt⊥",
                  field_scaled="v(x): err / max(1, cond)")
    near = [r for r in rows if r["e"] < 0.5]
    far = [r for r in rows if r["e"] >= 0.5]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
    for key in keys:
        style = dict(color="k", lw=2) if key == "field_scaled" else dict(lw=1)
        line, = axes[0].plot([r["e"] for r in near], [max(r[key], 1e-18) for r in near], marker=".",
                             label=labels[key], **style)
        axes[1].plot([r["one_minus_e"] for r in far], [max(r[key], 1e-18) for r in far], marker=".",
                     **{**style, "color": line.get_color()})
    k, one_minus_e_star = needle_fit(rows)
    grid = np.geomspace(1e-8, 1e-3, 50)
    axes[1].plot(grid, k / grid, "r--", lw=0.8, label=f"fit {k:.2g}/(1 − e)")
    for ax, xlabel in zip(axes, ("e (towards the sphere)", "1 − e (towards the needle)")):
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.axhline(LEVEL, color="r", ls=":", label=f"{LEVEL:g}")
        ax.axhline(np.finfo(float).eps, color="0.6", ls="--", lw=0.8, label="machine ε")
        ax.set_xlabel(xlabel)
    axes[1].invert_xaxis()
    axes[1].legend(fontsize=7)
    axes[0].set_ylabel("relative error vs mpmath (0 shown as 1e-18)")
    axes[0].legend(fontsize=7, ncol=2)
    fig.suptitle("analysis.theory in double precision against mpmath closed forms", fontsize=9)
    fig.tight_layout()
    fig.savefig(OUT / "theory.png", dpi=130)
    print(f"wrote {OUT / 'theory.png'}")
    for key in keys:
        worst = max(rows + sphere, key=lambda r: r[key])
        bad = crossings(rows + sphere, key)
        print(f"{key:14s} worst {worst[key]:.2e} at e = {worst['e']:.3e} (1-e = {worst['one_minus_e']:.2e});"
              + (f" >= {LEVEL:g} at e = {bad}" if bad else f" never reaches {LEVEL:g}"))
    print(f"field: worst error where cond <= 10: {max(r['field_well_conditioned'] for r in rows + sphere):.2e}; "
          f"largest cond {max(r['field_max_cond'] for r in rows + sphere):.3g}")
    k, one_minus_e_star = needle_fit(rows)
    print(f"needle end: field error ~ {k:.2g}/(1 - e), reaches {LEVEL:g} at 1 - e = {one_minus_e_star:.2g} "
          f"(bz/bx = {1 / math.sqrt(one_minus_e_star * (2 - one_minus_e_star)):.3g})")


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--per-decade", type=int, default=3, help="eccentricities per decade towards each end")
    args = tables.parse_args(p, OUT)
    if not args.plot_only:
        sweep(args.per_decade)
    analyse_and_plot(args.data)


if __name__ == "__main__":
    main()
