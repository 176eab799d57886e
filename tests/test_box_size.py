"""The box-size study's table: differences from the largest box and their intervals."""

import numpy as np
import pandas as pd
import pytest

from analysis.box_size import converged_difference


def _row(beta, L, cos, half, fixed=True):
    return {"beta": beta, "L_factor": L, "fixed_point": fixed, "cos_theta": cos,
            "cos_theta_low": cos - half, "cos_theta_high": cos + half}


def test_difference_from_the_largest_box_per_beta():
    table = pd.DataFrame([_row(4, 12, 0.78, 0.01), _row(4, 6, 0.81, 0.02), _row(4, 8, 0.80, 0.01),
                          _row(-4, 6, 0.93, 0.01), _row(-4, 12, 0.90, 0.05, fixed=False)])
    out = converged_difference(table).set_index(["beta", "L_factor"])
    assert out.loc[(4, 6), "delta_cos_theta"] == pytest.approx(0.03)
    assert out.loc[(4, 6), "delta_half_width"] == pytest.approx(np.hypot(0.02, 0.01))
    assert out.loc[(4, 12), "delta_cos_theta"] == pytest.approx(0.0)
    # no fixed point in the largest box: no difference to state
    assert np.isnan(out.loc[(-4, 6), "delta_cos_theta"])
