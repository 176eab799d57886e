"""Checks of the model parameters; every failure names the parameter and its value."""

import numpy as np


class TheoryParameterError(ValueError):
    """A parameter of the analytic model is outside its domain."""


def _as_float_array(value, name):
    try:
        return np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as err:
        raise TheoryParameterError(f"{name} must be a real number, got {value!r}") from err


def finite(value, name):
    """Return value as a float array after checking that it is finite (not NaN, not ±inf)."""
    array = _as_float_array(value, name)
    if not np.all(np.isfinite(array)):
        raise TheoryParameterError(f"{name} must be finite, got {value!r}")
    return array


def positive(value, name):
    """Return value as a float array after checking that it is finite and > 0."""
    array = finite(value, name)
    if not np.all(array > 0):
        raise TheoryParameterError(f"{name} must be positive, got {value!r}")
    return array


def semi_axes(bz, bx):
    """Check a prolate spheroid (or a sphere): 0 < bx ≤ bz, both finite.

    bx > bz would be an oblate spheroid, which the model does not describe.
    """
    bz_array = positive(bz, "bz")
    bx_array = positive(bx, "bx")
    if not np.all(bx_array <= bz_array):
        raise TheoryParameterError(
            f"bx must not exceed bz (oblate spheroids are outside the model), got bx={bx!r}, bz={bz!r}"
        )
    return bz_array, bx_array


def scalar(array, name):
    """Return a 0-d float array as a Python float; the field functions take one body at a time."""
    if array.ndim != 0:
        raise TheoryParameterError(f"{name} must be a scalar here, got an array of shape {array.shape}")
    return float(array)


def frame(value):
    """The reference frame of a field: "lab" (fluid at rest at infinity) or "body"."""
    if value not in ("lab", "body"):
        raise TheoryParameterError(f"frame must be 'lab' or 'body', got {value!r}")
    return value


def points(value):
    """Cartesian points as a float array of shape (..., 3)."""
    array = _as_float_array(value, "points")
    if array.ndim == 0 or array.shape[-1] != 3:
        raise TheoryParameterError(f"points must have shape (..., 3), got shape {array.shape}")
    return array
