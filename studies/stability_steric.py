"""Stability sweep 4: the steric contact function and force along paths into contact.

Two spheroids (bz = 6, bx = 3, the paper's; steric shapes inflated by dv = 0.05, σ0 = 2 dv,
ε0 = kT = 1) approach each other along a straight path, from 0.3 beyond the contact of the
steric shapes to past the divergence of the WCA potential (gap −σ0, where the bare surfaces
meet). For each configuration and distance R the engine's kernels give

* F(λ*) (engine.steric.elliptic_contact: Brent's root of S'(λ) on [0, 1]) and the residual
  S'(λ) at both ends of the bracket (S'(0) = A1(C2) > 0 > S'(1) = −A2(C1) must hold);
* F from an independent evaluation, max over λ of λ(1 − λ) rᵀ[(1 − λ)A1⁻¹ + λA2⁻¹]⁻¹ r
  (scipy's bounded scalar maximiser; the form engine/scene.py checks overlaps with), and
  the exact (R/d_c)² where the contact distance d_c is known (symmetric configurations);
* the force on body 1 (engine.steric.spheroid_pair_interaction) against the central
  difference of the energy, −∂U/∂C1 = ∂U/∂R, and whether the kernel refuses (ValueError).

Configurations: side by side parallel, tip to tip, T-shape, nearly parallel (axes 1e-8 rad
apart, side by side), a sphere pair (R = 3), and identical centres ± 1e-12 (no path: one
separation each, along and across the axis, and exactly zero).

    python studies/stability_steric.py               # ~10 s; CSV + figure
    python studies/stability_steric.py --plot-only

Writes results/stability/steric.csv, steric_points.csv and steric.png.
"""

import argparse
import math
import pathlib
import sys

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from engine import steric  # noqa: E402
from studies import tables  # noqa: E402

OUT = ROOT / "results" / "stability"
BZ, BX, DV = 6.0, 3.0, 0.05
SIGMA0, EPS0 = 2.0 * DV, 1.0
Z = np.array([0.0, 0.0, 1.0])
X = np.array([1.0, 0.0, 0.0])
TINY = 1e-8  # the nearly-parallel angle, rad


def configurations():
    """name -> (axis 1, axis 2, path direction, bz, bx, exact contact distance of the steric shapes or None)."""
    a, b = BZ + DV, BX + DV
    tilted = np.array([math.sin(TINY), 0.0, math.cos(TINY)])
    return {
        "side by side": (Z, Z, X, BZ, BX, 2 * b),
        "tip to tip": (Z, Z, Z, BZ, BX, 2 * a),
        "T-shape": (Z, X, Z, BZ, BX, a + b),  # the tip of 1 against the side of 2
        "nearly parallel (1e-8 rad)": (Z, tilted, X, BZ, BX, None),
        "sphere pair (R = 3)": (Z, Z, X, BX, BX, 2 * b),
    }


def independent_contact(A1, A2, R):
    """max over λ of λ(1 − λ) rᵀ[(1 − λ)A1⁻¹ + λA2⁻¹]⁻¹ r (the same F, another formula)."""
    from scipy.optimize import minimize_scalar

    inv1, inv2 = np.linalg.inv(A1), np.linalg.inv(A2)
    best = minimize_scalar(lambda lam: -lam * (1 - lam) * float(R @ np.linalg.solve((1 - lam) * inv1 + lam * inv2, R)),
                           bounds=(0.0, 1.0), method="bounded", options={"xatol": 1e-12})
    return -float(best.fun)


def pair(R, e1, e2, bz, bx):
    """(energy, force on 1, torque on 1) or None where the kernel refuses (ValueError)."""
    F1, T1 = np.zeros(3), np.zeros(3)
    try:
        energy = steric.spheroid_pair_interaction(R, e1, bz + DV, bx + DV, e2, bz + DV, bx + DV, SIGMA0, EPS0, F1, T1)
    except ValueError:
        return None
    return energy, F1, T1


def evaluate(name, R, e1, e2, bz, bx, contact):
    """One row: contact function, bracket, independent F, force and its energy-gradient check."""
    A1 = steric.orientation_matrix(e1, bz + DV, bx + DV)
    A2 = steric.orientation_matrix(e2, bz + DV, bx + DV)
    params = np.empty((7, 3))
    params[0:3], params[3:6], params[6] = A1, A2, R
    dist = float(np.linalg.norm(R))
    row = dict(config=name, R=dist, residual_0=steric._contact_residual(0.0, params),
               residual_1=steric._contact_residual(1.0, params))
    if dist == 0.0:
        F = lam = math.nan
    else:
        F, lam, _ = steric.elliptic_contact(A1, A2, R)
    row.update(F=F, lam=lam, F_independent=independent_contact(A1, A2, R) if dist > 0 else math.nan,
               F_exact=(dist / contact) ** 2 if contact else math.nan,
               gap=dist * (1 - 1 / math.sqrt(F)) if F > 0 else math.nan)
    result = pair(R, e1, e2, bz, bx)
    row["refused"] = result is None
    if result is None:
        row.update(energy=math.nan, force=math.nan, torque=math.nan, force_gradient_error=math.nan)
        return row
    energy, F1, T1 = result
    # math.hypot: near the divergence |F1| ~ 1e200, where np.linalg.norm's sum of squares overflows
    row.update(energy=energy, force=math.hypot(*F1), torque=math.hypot(*T1))
    # ∂U/∂R by central differences (step 1e-7 of the gap scale σ0), where both neighbours exist
    h = 1e-6 * SIGMA0
    grad = np.zeros(3)
    for k in range(3):
        step = np.zeros(3)
        step[k] = h
        plus, minus = pair(R + step, e1, e2, bz, bx), pair(R - step, e1, e2, bz, bx)
        if plus is None or minus is None:
            grad[k] = math.nan
            continue
        grad[k] = (plus[0] - minus[0]) / (2 * h)
    row["force_gradient_error"] = math.hypot(*(F1 - grad)) / row["force"] if row["force"] > 0 else 0.0
    return row


def sweep():
    rows = []
    for name, (e1, e2, direction, bz, bx, contact) in configurations().items():
        d_c = contact if contact else 2 * (bx + DV)
        for dist in np.linspace(d_c + 0.3, d_c - 1.5 * SIGMA0, 361):
            rows.append(evaluate(name, dist * direction, e1, e2, bz, bx, contact))
    points = []
    for label, offset in (("identical centres", np.zeros(3)), ("centres 1e-12 apart along the axis", 1e-12 * Z),
                          ("centres 1e-12 apart across the axis", 1e-12 * X),
                          ("centres 1e-12 apart, T-shape", 1e-12 * Z)):
        e2 = X if "T-shape" in label else Z
        row = evaluate(label, offset, Z, e2, BZ, BX, None)
        if not np.any(offset):
            row["contact_function_helper"] = steric.contact_function(np.zeros(3), Z, BZ + DV, BX + DV, offset, e2,
                                                                     BZ + DV, BX + DV)
        points.append(row)
    tables.write_rows(OUT / "steric.csv", rows)
    tables.write_rows(OUT / "steric_points.csv", points)
    return rows, points


def scene_accepts(gap):
    """Does engine.scene load two side-by-side bodies whose steric shapes are `gap` apart?"""
    import warnings

    from engine.scene import SceneError, scene_from_dict

    d = 2 * (BX + DV) + gap
    body = {"bz": BZ, "bx": BX, "B1": 0.0, "beta": 0.0, "orientation": [0, 0, 1]}
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            scene_from_dict({"box": [32, 32, 32], "fluid": {"density": 10, "collision": "srd+a", "dt": 0.02},
                             "run": {"steps": 10, "sample_every": 10}, "steric": {"safety_distance": DV},
                             "bodies": [{**body, "position": [16 - d / 2, 16, 16]}, {**body, "position": [16 + d / 2, 16, 16]}]})
    except SceneError as err:
        return False, str(err)
    return True, ""


def read(path):
    return tables.read_rows(path, text=("config",), flags=("refused",))


def summarise(rows, points):
    """Print, per configuration, the checks the module docstring lists."""
    print(f"{'configuration':30s} {'bracket':>7s} {'max|F-F_ind|/F':>14s} {'max|F-F_ex|/F':>13s} "
          f"{'max d2F/F':>9s} {'force ok':>8s} {'max|f|':>9s} {'refused from gap':>16s}")
    for name in dict.fromkeys(r["config"] for r in rows):
        sel = [r for r in rows if r["config"] == name]
        F = np.array([r["F"] for r in sel])
        bracket = all(r["residual_0"] > 0 > r["residual_1"] for r in sel)
        dev_ind = np.nanmax([abs(r["F"] - r["F_independent"]) / r["F"] for r in sel])
        dev_ex = np.nanmax([abs(r["F"] - r["F_exact"]) / r["F"] for r in sel]) if np.isfinite(sel[0]["F_exact"]) else math.nan
        # continuity: F is smooth (∝ R² along a straight path at fixed orientations), so its second
        # difference on the uniform path grid is 2 (ΔR)² F/R² ~ 1e-6 F; a jump would show as more
        second = np.max(np.abs(np.diff(F, 2)) / F[1:-1])
        alive = [r for r in sel if not r["refused"]]
        force_ok = all(np.isfinite(r["force"]) and r["force_gradient_error"] < 1e-5 for r in alive
                       if np.isfinite(r["force_gradient_error"]))
        refused = [r["gap"] for r in sel if r["refused"]]
        print(f"{name:30s} {str(bracket):>7s} {dev_ind:14.2e} {dev_ex:13.2e} {second:9.2e} {str(force_ok):>8s} "
              f"{max(r['force'] for r in alive):9.3g} {max(refused) if refused else math.nan:16.4g}")
    for r in points:
        print(f"{r['config']:38s} R = {r['R']:.0e}: S'(0) = {r['residual_0']:.3g}, S'(1) = {r['residual_1']:.3g}, "
              f"F = {r['F']:.3g}, gap = {r['gap']:.4g}, refused = {r['refused']}")
    print("expected second difference of a smooth F ∝ R² on this grid: 2 (ΔR/R)² = "
          f"{2 * (0.3 + 1.5 * SIGMA0) ** 2 / 360**2 / (2 * (BX + DV)) ** 2:.2e} (side by side)")
    for gap in (0.01 * SIGMA0, -0.01 * SIGMA0, -0.5 * SIGMA0):
        ok, why = scene_accepts(gap)
        print(f"scene with side-by-side steric shapes {gap / SIGMA0:+.2f} σ0 apart: "
              + ("accepted" if ok else f"refused ({why[:90]}...)"))


def plot(rows):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for name in dict.fromkeys(r["config"] for r in rows):
        sel = [r for r in rows if r["config"] == name]
        gap = np.array([r["gap"] for r in sel]) / SIGMA0
        line, = axes[0].plot(gap, [r["F"] for r in sel], label=name)
        alive = [r for r in sel if not r["refused"] and r["force"] > 0]
        axes[1].plot([r["gap"] / SIGMA0 for r in alive], [r["force"] for r in alive], color=line.get_color(), label=name)
    g = np.linspace(-0.98, 2 ** (1 / 6) - 1 - 1e-3, 400) * SIGMA0
    axes[1].plot(g / SIGMA0, [steric.wca_energy_and_force(x, SIGMA0, EPS0)[1] for x in g], "k--", lw=0.8,
                 label="u'(gap), WCA")
    axes[1].set_ylim(1e-3, 1e30)  # within 1e-15 of the divergence the force reaches 1e190 (finite)
    axes[1].legend(fontsize=7)
    axes[0].axhline(1.0, color="0.5", lw=0.8)
    axes[0].set_ylabel("contact function F(λ*)  (< 1: overlap)")
    axes[1].set_yscale("log")
    axes[1].set_ylabel("|force on body 1| (ε0/a, ε0 = kT); refused below −1")
    for ax in axes:
        ax.axvline(0.0, color="0.5", ls=":", lw=0.8)
        ax.axvline(-1.0, color="r", ls=":", lw=0.8)
        ax.set_xlabel("gap dR / σ0  (0: steric shapes touch; −1: bare surfaces meet)")
    axes[1].axvline(2 ** (1 / 6) - 1, color="0.5", ls="--", lw=0.8)
    axes[0].legend(fontsize=7)
    fig.suptitle(f"spheroids bz = {BZ:g}, bx = {BX:g}, dv = {DV:g} (σ0 = {SIGMA0:g}): straight paths into contact",
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(OUT / "steric.png", dpi=130)
    print(f"wrote {OUT / 'steric.png'}")


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    args = tables.parse_args(p, OUT)
    if args.plot_only:
        rows, points = read(args.data / "steric.csv"), read(args.data / "steric_points.csv")
    else:
        rows, points = sweep()
    summarise(rows, points)
    plot(rows)


if __name__ == "__main__":
    main()
