"""The flow field against an independent arbitrary-precision evaluation of the closed forms.

The reference below is written from the paper's closed forms directly (Eqs. 2, 9–10, 21–29,
B5–B6), in prolate spheroidal coordinates (τ, ζ), with the closed forms of H2, H3, U0,
α2 (the general form of Eq. 21), α5 and α6 and no series at all. Working precision grows
with τ so that the cancellation of the closed forms (∝ τ⁴, and ∝ τ0⁴ in the coefficients)
leaves > 30 correct digits.
A sphere (bx == bz, c = 0) has no spheroidal coordinates and uses Blake's closed form.

Accuracy criterion: relative error |v − v_ref|/|v_ref| (and |Ψ − Ψ_ref|/|Ψ_ref|) at most
1e-12 · max(1, κ), where κ = |p|·‖∂f/∂p‖/|f| is the condition number of the exact field
with respect to the point p itself. κ ≈ 1 almost everywhere; it is large only where the
field nearly vanishes close to the surface (the rest-frame stagnation points at the poles,
Ψ_body ≈ 0, and Ψ_lab ≈ 0 for B1 = 0), where even the rounding of the input point moves
the exact value by more than 1e-12 of itself. Run this file as a script for a summary.
"""

import math

import mpmath as mp
import numpy as np
import pytest

from analysis.theory import flow_field, stream_function, swim_speed

# ---------------------------------------------------------------- the reference ----------


def _precision(point, bz, bx):
    """Decimal digits for the closed forms at this point: 40 + 5 log10 τ (τ ≥ τ0 = 1/e)."""
    c = math.sqrt(max((bz - bx) * (bz + bx), 0.0))
    if c == 0.0:
        return 40
    tau = max(float(np.linalg.norm(point)), bz) / c
    return 40 + int(5 * math.log10(max(tau, 10.0)))


def _blake(point, R, B1, B2):
    """Lab-frame velocity and stream function of Blake's spherical squirmer (mp numbers)."""
    x, y, z = point
    rho = mp.sqrt(x * x + y * y)
    r = mp.sqrt(rho * rho + z * z)
    cos_t, sin_t = z / r, rho / r
    s = R / r
    u_r = mp.mpf(2) / 3 * B1 * s**3 * cos_t + B2 * (s**4 - s**2) * (3 * cos_t**2 - 1) / 2
    u_t = B1 * s**3 * sin_t / 3 + B2 * s**4 * sin_t * cos_t
    v_rho = u_r * sin_t + u_t * cos_t
    v_z = u_r * cos_t - u_t * sin_t
    psi = -B1 * R**3 * sin_t**2 / (3 * r) + B2 * sin_t**2 * cos_t * (R**2 - R**4 / r**2) / 2
    return v_rho, v_z, rho, psi


def _spheroid(point, bz, bx, B1, B2):
    """Lab-frame (v_ρ, v_z, ρ, Ψ) from Eq. 26 in spheroidal coordinates (mp numbers)."""
    x, y, z = point
    c = mp.sqrt(bz * bz - bx * bx)
    tau0 = bz / c
    rho = mp.sqrt(x * x + y * y)
    d_plus = mp.sqrt(rho * rho + (z + c) ** 2)
    d_minus = mp.sqrt(rho * rho + (z - c) ** 2)
    tau = (d_plus + d_minus) / (2 * c)
    zeta = (d_plus - d_minus) / (2 * c)

    def H2(t):
        return (1 - t * t) * mp.acoth(t) / 2 + t / 2

    def H3(t):
        return (1 - t * t) * t * mp.acoth(t) / 2 + (3 * t * t - 2) / 6

    def dH2(t):  # d/dτ of H2
        return 1 - t * mp.acoth(t)

    def dH3(t):  # d/dτ of H3
        return (1 - 3 * t * t) * mp.acoth(t) / 2 + 3 * t / 2

    k0 = mp.acoth(tau0)
    U0 = B1 * tau0 * (tau0 - (tau0**2 - 1) * k0)  # Eq. 29
    alpha2 = 2 * c**2 * (U0 * (tau0**2 + 1) - 2 * B1 * tau0**2) / ((tau0**2 + 1) * k0 - tau0)  # Eq. 21
    denominator = 3 * tau0 + (1 - 3 * tau0**2) * k0
    alpha5 = c**2 * 4 * B2 * tau0 / denominator  # Eq. 24
    alpha6 = c**2 * B2 * tau0 * (mp.mpf(2) / 3 - tau0**2 + tau0 * (tau0**2 - 1) * k0) / denominator  # Eq. 25

    # 1 − ζ² from ρ² = c²(τ² − 1)(1 − ζ²): on the axis ζ = ±1 must not round past 1.
    one_minus_zeta2 = rho * rho / (c * c * (tau * tau - 1))
    psi = alpha2 * H2(tau) * one_minus_zeta2 / 2 + alpha5 * H3(tau) * one_minus_zeta2 * zeta / 2
    psi += alpha6 * zeta * one_minus_zeta2
    dpsi_dzeta = -alpha2 * H2(tau) * zeta + (alpha5 * H3(tau) / 2 + alpha6) * (1 - 3 * zeta * zeta)
    # ∂Ψ/∂τ / √(1−ζ²): the factor (1 − ζ²) of ∂Ψ/∂τ divided out by hand (finite on the axis).
    dpsi_dtau_reduced = mp.sqrt(one_minus_zeta2) * (alpha2 * dH2(tau) / 2 + alpha5 * dH3(tau) * zeta / 2)
    root = mp.sqrt(tau * tau - zeta * zeta)
    v_tau = dpsi_dzeta / (c * c * root * mp.sqrt(tau * tau - 1))  # Eq. 9
    v_zeta = -dpsi_dtau_reduced / (c * c * root)  # Eq. 10
    # Unit vectors (ρ, z components): the τ and ζ derivatives of Eq. 2, normalised.
    e_tau = (tau * mp.sqrt(one_minus_zeta2) / root, zeta * mp.sqrt(tau * tau - 1) / root)
    e_zeta = (-zeta * mp.sqrt(tau * tau - 1) / root, tau * mp.sqrt(one_minus_zeta2) / root)
    v_rho = v_tau * e_tau[0] + v_zeta * e_zeta[0]
    v_z = v_tau * e_tau[1] + v_zeta * e_zeta[1]
    return v_rho, v_z, rho, psi


def reference_lab(point, bz, bx, B1, B2, dps=None):
    """(v as 3 mp numbers, Ψ) of the lab-frame field at one float point, to ≥ 30 digits."""
    dps = dps or _precision(point, bz, bx)
    with mp.workdps(dps):
        p = [mp.mpf(float(q)) if not isinstance(q, mp.mpf) else q for q in point]
        bz_, bx_, B1_, B2_ = (mp.mpf(float(q)) for q in (bz, bx, B1, B2))
        if bz_ == bx_:
            v_rho, v_z, rho, psi = _blake(p, bz_, B1_, B2_)
        else:
            v_rho, v_z, rho, psi = _spheroid(p, bz_, bx_, B1_, B2_)
        if rho == 0:
            v = [mp.mpf(0), mp.mpf(0), v_z]
        else:
            v = [v_rho * p[0] / rho, v_rho * p[1] / rho, v_z]
        return v, psi


def reference_swim_speed(bz, bx, B1):
    with mp.workdps(60):
        bz_, bx_ = mp.mpf(float(bz)), mp.mpf(float(bx))
        if bz_ == bx_:
            return 2 * mp.mpf(float(B1)) / 3
        tau0 = bz_ / mp.sqrt(bz_**2 - bx_**2)
        return mp.mpf(float(B1)) * tau0 * (tau0 - (tau0**2 - 1) * mp.acoth(tau0))


def reference_with_gradients(point, bz, bx, B1, B2):
    """Reference v, Ψ and their Jacobian/gradient (central differences at high precision)."""
    dps = _precision(point, bz, bx) + 40
    with mp.workdps(dps):
        p = [mp.mpf(float(q)) for q in point]
        size = mp.sqrt(sum(q * q for q in p))
        h = size * mp.mpf(10) ** (-(dps // 3))
        v, psi = reference_lab(p, bz, bx, B1, B2, dps)
        jac, grad = [], []
        for axis in range(3):
            plus = list(p)
            minus = list(p)
            plus[axis] += h
            minus[axis] -= h
            v_plus, psi_plus = reference_lab(plus, bz, bx, B1, B2, dps)
            v_minus, psi_minus = reference_lab(minus, bz, bx, B1, B2, dps)
            jac.append([(a - b) / (2 * h) for a, b in zip(v_plus, v_minus)])
            grad.append((psi_plus - psi_minus) / (2 * h))
        return v, psi, jac, grad, p


# ---------------------------------------------------------------- the grid ---------------

ECCENTRICITIES_FULL = [0.0, "min", 1e-6, 1e-4, 1e-2, 0.1, 0.5, 0.9, 0.99, 0.999]
SCALES_FULL = [1 + 1e-6, 1 + 1e-3, 1.1, 2.0, 10.0, 1e2, 1e4, 1e6]
POLAR_ANGLES_FULL = [0.0, 0.2, 0.9, math.pi / 2, 2.1, 2.9, math.pi]
MODES = [(1.0, 0.0), (0.0, 1.0), (1.0, 3.0), (1.0, -3.0)]
AZIMUTH = 0.7


def semi_axes_for(eccentricity, bz=1.0):
    """(bz, bx) of a given eccentricity; "min" is the smallest e > 0 that doubles resolve.

    e = 1e-9 itself cannot be represented: bx = bz √(1 − e²) rounds to bz below e ≈ 1e-8,
    so the nearly-spherical end of the grid is bx = nextafter(bz, 0), e ≈ 1.5e-8.
    """
    if eccentricity == "min":
        return bz, float(np.nextafter(bz, 0.0))
    return bz, bz * math.sqrt((1 - eccentricity) * (1 + eccentricity))


def grid_points(bz, bx, scales, polar_angles):
    points = []
    for theta in polar_angles:
        direction = np.array(
            [math.sin(theta) * math.cos(AZIMUTH), math.sin(theta) * math.sin(AZIMUTH), math.cos(theta)]
        )
        on_surface = direction / math.sqrt((direction[0] ** 2 + direction[1] ** 2) / bx**2 + direction[2] ** 2 / bz**2)
        points.extend(s * on_surface for s in scales)
    return np.array(points)


def grid_errors(eccentricities, scales, polar_angles):
    """Relative errors and condition numbers of v and Ψ, both frames, all MODES."""
    rows = []
    for eccentricity in eccentricities:
        bz, bx = semi_axes_for(eccentricity)
        points = grid_points(bz, bx, scales, polar_angles)
        modes = {}
        for unit in ((1.0, 0.0), (0.0, 1.0)):
            modes[unit] = [reference_with_gradients(p, bz, bx, *unit) for p in points]
        for B1, B2 in MODES:
            U0 = reference_swim_speed(bz, bx, B1)
            for frame in ("lab", "body"):
                v_num = flow_field(points, bz, bx, B1, B2, frame=frame)
                psi_num = stream_function(points, bz, bx, B1, B2, frame=frame)
                for i, p in enumerate(points):
                    r1, r2 = modes[(1.0, 0.0)][i], modes[(0.0, 1.0)][i]
                    with mp.workdps(_precision(p, bz, bx) + 40):
                        pm = r1[4]
                        v = [B1 * a + B2 * b for a, b in zip(r1[0], r2[0])]
                        psi = B1 * r1[1] + B2 * r2[1]
                        jac = [[B1 * a + B2 * b for a, b in zip(ja, jb)] for ja, jb in zip(r1[2], r2[2])]
                        grad = [B1 * a + B2 * b for a, b in zip(r1[3], r2[3])]
                        if frame == "body":
                            v[2] -= U0
                            psi += U0 * (pm[0] ** 2 + pm[1] ** 2) / 2
                            grad[0] += U0 * pm[0]
                            grad[1] += U0 * pm[1]
                        size = mp.sqrt(sum(q * q for q in pm))
                        v_norm = mp.sqrt(sum(q * q for q in v))
                        jac_norm = mp.sqrt(sum(q * q for row in jac for q in row))
                        grad_norm = mp.sqrt(sum(q * q for q in grad))
                        err_v = mp.sqrt(sum((mp.mpf(float(a)) - b) ** 2 for a, b in zip(v_num[i], v))) / v_norm
                        err_psi = abs(mp.mpf(float(psi_num[i])) - psi) / abs(psi) if psi != 0 else mp.mpf(0)
                        cond_v = jac_norm * size / v_norm
                        cond_psi = grad_norm * size / abs(psi) if psi != 0 else mp.mpf(1)
                    rows.append(
                        dict(e=eccentricity, scale=float(size), B1=B1, B2=B2, frame=frame, point=p,
                             err_v=float(err_v), cond_v=float(cond_v), err_psi=float(err_psi), cond_psi=float(cond_psi))
                    )
    return rows


TOLERANCE = 1e-12


def _check(rows):
    assert rows
    for row in rows:
        assert np.isfinite(row["err_v"]) and np.isfinite(row["err_psi"]), row
        assert row["err_v"] <= TOLERANCE * max(1.0, row["cond_v"]), row
        assert row["err_psi"] <= TOLERANCE * max(1.0, row["cond_psi"]), row


# ---------------------------------------------------------------- tests ------------------


def test_reference_satisfies_boundary_conditions():
    """The reference itself: no penetration and u = u_sq (body frame) on the surface, to 1e-30."""
    bz, bx, B1, B2 = 2.0, 1.0, 0.8, 1.7
    with mp.workdps(60):
        c = mp.sqrt(mp.mpf(bz) ** 2 - mp.mpf(bx) ** 2)
        U0 = reference_swim_speed(bz, bx, B1)
        for zeta in (mp.mpf("-0.9"), mp.mpf("-0.3"), mp.mpf("0.1"), mp.mpf("0.7")):
            z = bz * zeta
            rho = mp.mpf(bx) * mp.sqrt(1 - zeta * zeta)
            v, _ = reference_lab([rho, mp.mpf(0), z], bz, bx, B1, B2, dps=60)
            v[2] -= U0
            norm = mp.sqrt((z / bz**2) ** 2 + (rho / bx**2) ** 2)
            s = ((z / bz**2) / norm, -(rho / bx**2) / norm)  # tangent, (ρ, z)
            u_sq = (B1 + B2 * zeta) * (rho / bx**2) / norm
            assert abs(v[0] * s[1] * -1 + v[2] * s[0]) < mp.mpf(10) ** -30  # v·n = 0, n ∝ (−s_z, s_ρ)
            assert abs(v[0] - u_sq * s[0]) < mp.mpf(10) ** -30
            assert abs(v[2] - u_sq * s[1]) < mp.mpf(10) ** -30
        assert c > 0


def test_reference_coefficient_alpha2_is_the_corrected_simplified_form():
    """Misprint (docs/theory.md): Eq. 21 with U0 of Eq. 29 equals −2 B1 c² τ0 (τ0² − 1), not +."""
    with mp.workdps(50):
        bz, bx, B1 = mp.mpf(3), mp.mpf(1), mp.mpf("0.4")
        c = mp.sqrt(bz**2 - bx**2)
        tau0 = bz / c
        k0 = mp.acoth(tau0)
        U0 = B1 * tau0 * (tau0 - (tau0**2 - 1) * k0)
        alpha2 = 2 * c**2 * (U0 * (tau0**2 + 1) - 2 * B1 * tau0**2) / ((tau0**2 + 1) * k0 - tau0)
        assert abs(alpha2 + 2 * B1 * c**2 * tau0 * (tau0**2 - 1)) < mp.mpf(10) ** -40


@pytest.mark.parametrize("eccentricity", [0.0, "min", 1e-4, 0.5, 0.999])
def test_swim_speed_against_reference(eccentricity):
    bz, bx = semi_axes_for(eccentricity, bz=6.0)
    exact = reference_swim_speed(bz, bx, 0.05)
    assert abs(float(swim_speed(bz, bx, 0.05)) - float(exact)) <= 1e-13 * float(exact)


def test_field_against_reference_small_grid():
    """A few seconds: the extreme eccentricities, near and far, three directions."""
    rows = grid_errors(["min", 1e-4, 0.5, 0.999], [1 + 1e-6, 1.1, 1e3, 1e6], [0.0, 0.9, 2.1])
    _check(rows)
    well_conditioned = [r for r in rows if r["cond_v"] <= 10]
    assert max(r["err_v"] for r in well_conditioned) <= TOLERANCE


def test_sphere_against_reference_small_grid():
    rows = grid_errors([0.0], [1 + 1e-6, 2.0, 1e6], [0.3, math.pi / 2])
    _check(rows)


def test_field_across_the_series_crossover():
    """Points on both sides of w = c²/A² = W_CROSSOVER (series inside, closed form outside)."""
    from analysis.theory.gegenbauer import W_CROSSOVER

    bz, bx = semi_axes_for(0.95)
    c = math.sqrt((bz - bx) * (bz + bx))
    errors = []
    for side in (1 - 1e-9, 1 + 1e-9):
        major = c / math.sqrt(W_CROSSOVER) * side  # confocal semi-axes A, B
        minor = math.sqrt(major**2 - c**2)
        for zeta in (-0.8, 0.1, 0.6):
            point = np.array([minor * math.sqrt(1 - zeta**2), 0.0, major * zeta])
            v_ref, _ = reference_lab(point, bz, bx, 1.0, 3.0)
            v = flow_field(point, bz, bx, 1.0, 3.0)
            norm = math.sqrt(sum(float(q) ** 2 for q in v_ref))
            errors.append(math.sqrt(sum((a - float(b)) ** 2 for a, b in zip(v, v_ref))) / norm)
    assert max(errors) <= TOLERANCE


@pytest.mark.slow
def test_field_against_reference_full_grid():
    _check(grid_errors(ECCENTRICITIES_FULL, SCALES_FULL, POLAR_ANGLES_FULL))


def random_errors(n, seed=1606):
    """Random shapes (e log-uniform in [1e-8, 0.1] or uniform in [0.1, 0.999]), distances
    log-uniform in [1e-6, 1e6] beyond the surface, random directions, mixed modes."""
    rng = np.random.default_rng(seed)
    rows = []
    for _ in range(n):
        e = 10 ** rng.uniform(-8, -1) if rng.random() < 0.5 else rng.uniform(0.1, 0.999)
        bz = 10 ** rng.uniform(-1, 1)
        bz, bx = semi_axes_for(e, bz)
        d = rng.normal(size=3)
        d /= np.linalg.norm(d)
        point = d / math.sqrt((d[0] ** 2 + d[1] ** 2) / bx**2 + d[2] ** 2 / bz**2) * (1 + 10 ** rng.uniform(-6, 6))
        B1, B2 = rng.normal(size=2)
        frame = "lab" if rng.random() < 0.5 else "body"
        v, psi, jac, grad, pm = reference_with_gradients(point, bz, bx, B1, B2)
        with mp.workdps(_precision(point, bz, bx) + 40):
            if frame == "body":
                U0 = reference_swim_speed(bz, bx, B1)
                v[2] -= U0
                psi += U0 * (pm[0] ** 2 + pm[1] ** 2) / 2
                grad[0] += U0 * pm[0]
                grad[1] += U0 * pm[1]
            size = mp.sqrt(sum(q * q for q in pm))
            v_norm = mp.sqrt(sum(q * q for q in v))
            v_num = flow_field(point, bz, bx, B1, B2, frame=frame)
            psi_num = stream_function(point, bz, bx, B1, B2, frame=frame)
            rows.append(dict(
                e=e, scale=float(size / bz), B1=B1, B2=B2, frame=frame, point=point,
                err_v=float(mp.sqrt(sum((mp.mpf(float(a)) - b) ** 2 for a, b in zip(v_num, v))) / v_norm),
                cond_v=float(mp.sqrt(sum(q * q for row in jac for q in row)) * size / v_norm),
                err_psi=float(abs(mp.mpf(float(psi_num)) - psi) / abs(psi)),
                cond_psi=float(mp.sqrt(sum(q * q for q in grad)) * size / abs(psi)),
            ))
    return rows


@pytest.mark.slow
def test_field_against_reference_random_points():
    _check(random_errors(400))


def _report(rows, title):
    print(f"{title}: {len(rows)} evaluations (points × modes × frames)")
    for key in ("v", "psi"):
        err = np.array([r["err_" + key] for r in rows])
        cond = np.array([r["cond_" + key] for r in rows])
        good = cond <= 10
        worst = rows[int(np.argmax(np.where(good, err, -1)))]
        print(f"  {key}: worst relative error where cond <= 10 ({good.sum()} values): {err[good].max():.2e}"
              f" (e={worst['e']}, |p|={worst['scale']:.3g}, B=({worst['B1']:.3g},{worst['B2']:.3g}), {worst['frame']})")
        ratio = err / np.maximum(1.0, cond)
        worst = rows[int(np.argmax(ratio))]
        print(f"  {key}: worst error / max(1, cond) over all: {ratio.max():.2e}; largest cond {cond.max():.2e};"
              f" {np.sum(err > TOLERANCE)} values above 1e-12"
              + (f", all with cond > {cond[err > TOLERANCE].min():.3g}" if np.any(err > TOLERANCE) else ""))


def summary():
    _report(grid_errors(ECCENTRICITIES_FULL, SCALES_FULL, POLAR_ANGLES_FULL), "grid")
    _report(random_errors(400), "random")


if __name__ == "__main__":
    summary()
