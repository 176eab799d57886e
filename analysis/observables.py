"""Observables of a pair of spheroidal squirmers from a run file.

A run is an xarray Dataset with ``position``, ``orientation`` (unit axis e), ``velocity`` and
``angular_velocity`` of dims (time, body, component), ``quaternion`` (time, body,
quaternion_component), the per-body semi-axes ``bz``, ``bx`` (variables on ``body``) and the
global attributes ``box`` (three box lengths) and ``walls`` ("none" or "slit"; with a slit, y
is not periodic). The pair observables use bodies 0 and 1.

Surface distance
----------------
For two convex bodies B1, B2 with support functions h1, h2 the signed distance

    d = max over unit n of  f(n) = n·(C2 − C1) − h1(n) − h2(n)

is the Euclidean distance between the bodies when they are apart (a separating-axis /
Fenchel duality statement), and minus the penetration depth (the shortest translation that
separates them) when they overlap. A spheroid with semi-axes bz (along e) and bx has
h(n) = sqrt(bx² + (bz² − bx²)(e·n)²) for unit n, and its support point in direction n is
x(n) = C + M n / h(n), M = bx² (1 − e eᵀ) + bz² e eᵀ. We maximise f on the unit sphere by a
Riemannian Newton iteration with backtracking, in closed form (no matrix inverse).

Every n gives a certificate for separated bodies: f(n) ≤ d ≤ |x2(−n) − x1(n)|, so the result
is accepted from the single start n = R̂ when that gap is below 1e-10 of the length scale;
otherwise (and always for overlapping bodies, where a local maximum need not be global) the
iteration is restarted from 27 directions and the best value kept. The contact-function
distance dR of the steric model is an approximation of d; this is the exact one.
"""

import numpy as np
import xarray as xr

from engine.geometry import minimum_image


class ObservableInputError(ValueError):
    """A run file or an argument does not fit the observable (the message says which)."""


# 26 directions of a cube's faces, edges and vertices: restarts for the global maximum
_CUBE = np.array([[i, j, k] for i in (-1, 0, 1) for j in (-1, 0, 1) for k in (-1, 0, 1) if (i, j, k) != (0, 0, 0)],
                 dtype=float)
_RESTART_DIRECTIONS = _CUBE / np.linalg.norm(_CUBE, axis=1)[:, None]


def _dot(a, b):
    return np.einsum("...i,...i->...", a, b)


def _normalise(v):
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


class _PairGeometry:
    """Two spheroids per frame, flattened to K frames: R = C2 − C1, axes e1, e2, bz², bx²."""

    def __init__(self, R, e1, bz1, bx1, e2, bz2, bx2):
        self.R, self.e1, self.e2 = R, e1, e2
        self.bx1_sq, self.stretch1 = bx1**2, bz1**2 - bx1**2
        self.bx2_sq, self.stretch2 = bx2**2, bz2**2 - bx2**2
        self.length = np.linalg.norm(R, axis=-1) + np.maximum(bz1, bx1) + np.maximum(bz2, bx2)

    def take(self, index):
        sub = object.__new__(_PairGeometry)
        for name in ("R", "e1", "e2", "bx1_sq", "stretch1", "bx2_sq", "stretch2", "length"):
            setattr(sub, name, getattr(self, name)[index])
        return sub

    def support(self, n):
        """h1(n), h2(n) and the support offsets M1 n/h1, M2 n/h2 for unit n (K, 3)."""
        c1, c2 = _dot(self.e1, n), _dot(self.e2, n)
        h1 = np.sqrt(self.bx1_sq + self.stretch1 * c1 * c1)
        h2 = np.sqrt(self.bx2_sq + self.stretch2 * c2 * c2)
        g1 = (self.bx1_sq[:, None] * n + (self.stretch1 * c1)[:, None] * self.e1) / h1[:, None]
        g2 = (self.bx2_sq[:, None] * n + (self.stretch2 * c2)[:, None] * self.e2) / h2[:, None]
        return h1, h2, g1, g2

    def objective(self, n):
        h1, h2, _, _ = self.support(n)
        return _dot(self.R, n) - h1 - h2


def _tangent_basis(n):
    """Orthonormal t1, t2 perpendicular to unit vectors n (K, 3)."""
    helper = np.zeros_like(n)
    helper[np.arange(len(n)), np.argmin(np.abs(n), axis=1)] = 1.0
    t1 = _normalise(np.cross(n, helper))
    return t1, np.cross(n, t1)


def _maximise_on_sphere(geometry, n, max_iter=100):
    """Riemannian Newton ascent of f(n) = n·R − h1(n) − h2(n) from the unit vectors n (K, 3).

    In a tangent basis t_k of n the gradient is g_k = t_k·(R − ∇h1 − ∇h2) and the Riemannian
    Hessian H_kl = −Σ_i [bx_i² δ_kl + s_i (e_i·t_k)(e_i·t_l) − (∇h_i·t_k)(∇h_i·t_l)]/h_i − f δ_kl
    (s_i = bz_i² − bx_i²; the −f δ_kl is the sphere's curvature term, since n·∇f = f).
    Where H is not negative definite it is shifted; steps are capped at 0.5 rad and halved
    until f does not decrease.
    """
    f = geometry.objective(n)
    active = np.ones(len(n), dtype=bool)
    for _ in range(max_iter):
        if not active.any():
            break
        idx = np.flatnonzero(active)
        geo = geometry.take(idx)
        m = n[idx]
        h1, h2, g1, g2 = geo.support(m)
        grad = geo.R - g1 - g2
        fm = _dot(geo.R, m) - h1 - h2
        t1, t2 = _tangent_basis(m)
        g = np.stack([_dot(t1, grad), _dot(t2, grad)], axis=-1)
        H = np.zeros((len(idx), 2, 2))
        bodies = ((geo.bx1_sq, geo.stretch1, geo.e1, h1, g1), (geo.bx2_sq, geo.stretch2, geo.e2, h2, g2))
        for bx_sq, stretch, e, h, gh in bodies:
            et = np.stack([_dot(e, t1), _dot(e, t2)], axis=-1)
            ght = np.stack([_dot(gh, t1), _dot(gh, t2)], axis=-1)
            H -= (bx_sq[:, None, None] * np.eye(2) + stretch[:, None, None] * et[:, :, None] * et[:, None, :]
                  - ght[:, :, None] * ght[:, None, :]) / h[:, None, None]
        H -= fm[:, None, None] * np.eye(2)
        # largest eigenvalue of the symmetric 2×2; shift it below −μ to ascend
        a, b, c = H[:, 0, 0], H[:, 0, 1], H[:, 1, 1]
        lam_max = 0.5 * (a + c) + np.sqrt(0.25 * (a - c) ** 2 + b * b)
        mu = 1e-3 * geo.length
        shift = np.where(lam_max > -mu, lam_max + mu, 0.0)
        a, c = a - shift, c - shift
        det = a * c - b * b
        xi = np.stack([-(c * g[:, 0] - b * g[:, 1]) / det, -(a * g[:, 1] - b * g[:, 0]) / det], axis=-1)
        size = np.linalg.norm(xi, axis=-1)
        xi *= np.minimum(1.0, 0.5 / np.maximum(size, 1e-300))[:, None]
        step = xi[:, 0:1] * t1 + xi[:, 1:2] * t2
        # backtracking: accept the largest step 2^-j that does not lower f
        accepted = np.zeros(len(idx), dtype=bool)
        n_new = m.copy()
        f_new = fm.copy()
        scale = 1.0
        for _ in range(40):
            todo = ~accepted
            trial = _normalise(m[todo] + scale * step[todo])
            f_trial = geo.take(np.flatnonzero(todo)).objective(trial)
            ok = f_trial >= fm[todo]
            where = np.flatnonzero(todo)[ok]
            n_new[where], f_new[where] = trial[ok], f_trial[ok]
            accepted[where] = True
            if accepted.all():
                break
            scale *= 0.5
        n[idx], f[idx] = n_new, f_new
        # converged: tangent gradient at round-off level, or no ascent step left
        moved = np.linalg.norm(n_new - m, axis=-1)
        done = (np.linalg.norm(g, axis=-1) <= 1e-13 * geo.length) | ~accepted | (moved < 1e-15)
        active[idx[done]] = False
    return n, f


def spheroid_surface_distance(C1, e1, bz1, bx1, C2, e2, bz2, bx2, box=None, periodic=None, return_points=False):
    """Signed shortest distance between the surfaces of two spheroids (vectorised).

    C, e: centres and symmetry axes (..., 3) (e need not be normalised); bz, bx: semi-axes
    along and across e, scalars or (...). Positive: the Euclidean distance between the two
    surfaces; negative: minus the penetration depth (the shortest translation that separates
    overlapping bodies). Method: maximise the separating-axis function
    f(n) = n·(C2 − C1) − h1(n) − h2(n) over unit n (module docstring).

    box, periodic: apply the minimum-image convention to C2 − C1. With return_points, also
    returns n (the unit normal from 1 towards 2) and the support points x1 = C1 + M1 n/h1,
    x2 = C1 + R − M2 n/h2 (the closest points when apart, the deepest points when overlapping).
    """
    C1, C2, e1, e2 = (np.asarray(v, dtype=np.float64) for v in (C1, C2, e1, e2))
    R = C2 - C1
    if box is not None or periodic is not None:
        if box is None or periodic is None:
            raise ObservableInputError("give both box and periodic for the minimum image, or neither")
        R = minimum_image(R, box, periodic)
    shape = np.broadcast_shapes(R.shape, e1.shape, e2.shape, np.shape(bz1) + (3,), np.shape(bx1) + (3,),
                                np.shape(bz2) + (3,), np.shape(bx2) + (3,))
    if shape[-1] != 3:
        raise ObservableInputError(f"positions and axes must end in a dimension of 3, got shape {shape}")
    frames = shape[:-1]
    flat = lambda v: np.broadcast_to(v, shape).reshape(-1, 3)  # noqa: E731
    scalar = lambda v, name: _positive(np.broadcast_to(v, frames).reshape(-1), name)  # noqa: E731
    R, e1, e2 = flat(R), flat(e1), flat(e2)
    if not np.all(np.isfinite(R)):
        raise ObservableInputError("centres must be finite")
    for name, e in (("e1", e1), ("e2", e2)):
        norms = np.linalg.norm(e, axis=-1)
        if not np.all(np.isfinite(norms) & (norms > 0)):
            raise ObservableInputError(f"orientation {name} must be finite and non-zero")
    geometry = _PairGeometry(R, _normalise(e1), scalar(bz1, "bz1"), scalar(bx1, "bx1"),
                             _normalise(e2), scalar(bz2, "bz2"), scalar(bx2, "bx2"))

    # first pass from n = R̂ (or z for coincident centres)
    dist = np.linalg.norm(R, axis=-1)
    n0 = np.where(dist[:, None] > 0, R / np.where(dist > 0, dist, 1.0)[:, None], np.array([0.0, 0.0, 1.0]))
    n, f = _maximise_on_sphere(geometry, n0.copy())
    h1, h2, g1, g2 = geometry.support(n)
    primal = np.linalg.norm(R - g2 - g1, axis=-1)  # |x2(−n) − x1(n)| ≥ d ≥ f(n)
    certified = (f > 0) & (primal - f <= 1e-10 * geometry.length)

    # restarts for frames without a certificate
    redo = np.flatnonzero(~certified)
    if len(redo):
        k = len(_RESTART_DIRECTIONS)
        geo = geometry.take(np.repeat(redo, k))
        starts = np.tile(_RESTART_DIRECTIONS, (len(redo), 1))
        n_r, f_r = _maximise_on_sphere(geo, starts)
        f_r = f_r.reshape(len(redo), k)
        best = np.argmax(f_r, axis=1)
        f_best = f_r[np.arange(len(redo)), best]
        n_best = n_r.reshape(len(redo), k, 3)[np.arange(len(redo)), best]
        better = f_best > f[redo]
        f[redo[better]] = f_best[better]
        n[redo[better]] = n_best[better]

    distance = f.reshape(frames)
    if not return_points:
        return distance
    _, _, g1, g2 = geometry.support(n)
    C1_flat = np.broadcast_to(C1, shape).reshape(-1, 3)
    x1 = (C1_flat + g1).reshape(shape)
    x2 = (C1_flat + R - g2).reshape(shape)
    return distance, n.reshape(shape), x1, x2


def _positive(values, name):
    values = np.asarray(values, dtype=np.float64)
    if not np.all(np.isfinite(values) & (values > 0)):
        raise ObservableInputError(f"semi-axis {name} must be positive and finite, got {values.ravel()[:4].tolist()}")
    return values


# ---------------------------------------------------------------------------
# Observables of a run Dataset
# ---------------------------------------------------------------------------


def _require_pair(ds, variable):
    if variable not in ds:
        raise ObservableInputError(f"run has no variable {variable!r}")
    n_body = ds.sizes.get("body", 0)
    if n_body < 2:
        raise ObservableInputError(f"pair observables need at least 2 bodies, the run has body = {n_body}")


def _semi_axes(ds, values, attribute):
    if values is None:
        if attribute not in ds.data_vars:
            raise ObservableInputError(f"semi-axes not given and the run has no variable {attribute!r}")
        values = ds[attribute].values
    values = np.atleast_1d(np.asarray(values, dtype=np.float64))
    if len(values) < 2:
        raise ObservableInputError(f"{attribute} must list a semi-axis per body, got {values.tolist()}")
    return _positive(values, attribute)


def periodicity(ds):
    """Box lengths and periodic flags of a run: x and z periodic, y too unless walls == "slit"."""
    if "box" not in ds.attrs:
        raise ObservableInputError("run has no attribute 'box'")
    box = np.asarray(ds.attrs["box"], dtype=np.float64).ravel()
    if box.shape != (3,) or not np.all(np.isfinite(box) & (box > 0)):
        raise ObservableInputError(f"attribute box must be three positive lengths, got {box.tolist()}")
    walls = ds.attrs.get("walls", "none")
    if walls not in ("none", "slit"):
        raise ObservableInputError(f"attribute walls must be 'none' or 'slit', got {walls!r}")
    return box, np.array([True, walls == "none", True])


def _unit_axes(ds):
    e = ds["orientation"]
    return e / np.sqrt((e * e).sum("component"))


def cos_theta(ds):
    """cos θ = e1·e2 of bodies 0 and 1 (axes renormalised), a DataArray over time."""
    _require_pair(ds, "orientation")
    e = _unit_axes(ds)
    out = (e.isel(body=0) * e.isel(body=1)).sum("component")
    out.name = "cos_theta"
    out.attrs = {"long_name": "cosine of the angle between the axes of bodies 0 and 1", "units": "1"}
    return out.drop_vars(["body"], errors="ignore")


def surface_distance(ds, bz=None, bx=None):
    """Signed shortest distance between the surfaces of bodies 0 and 1, a DataArray over time.

    Positive when apart (the exact Euclidean distance), negative when overlapping (minus the
    penetration depth); computed by spheroid_surface_distance (module docstring) with the
    minimum image in the periodic directions of the run. bz, bx: per-body semi-axes, read from
    the run's variables bz, bx (on `body`) when not given.
    """
    _require_pair(ds, "position")
    _require_pair(ds, "orientation")
    bz = _semi_axes(ds, bz, "bz")
    bx = _semi_axes(ds, bx, "bx")
    box, periodic = periodicity(ds)
    C = ds["position"].transpose("time", "body", "component").values
    e = ds["orientation"].transpose("time", "body", "component").values
    d = spheroid_surface_distance(C[:, 0], e[:, 0], bz[0], bx[0], C[:, 1], e[:, 1], bz[1], bx[1],
                                  box=box, periodic=periodic)
    return xr.DataArray(d, coords={"time": ds["time"]} if "time" in ds.coords else None, dims=("time",),
                        name="surface_distance",
                        attrs={"long_name": "signed shortest distance between the surfaces of bodies 0 and 1",
                               "units": "a"})


def swimming_speed(ds):
    """Swimming speed e·U of every body, a DataArray over (time, body)."""
    if "velocity" not in ds or "orientation" not in ds:
        raise ObservableInputError("run needs the variables 'velocity' and 'orientation'")
    out = (_unit_axes(ds) * ds["velocity"]).sum("component").transpose("time", "body")
    out.name = "swimming_speed"
    out.attrs = {"long_name": "velocity along the body axis, e·U", "units": "a/time"}
    return out
