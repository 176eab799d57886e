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


def test_the_table_takes_each_points_seconds_from_the_cost_records_its_labels_name():
    from analysis.box_size import markdown
    from analysis.sweep import GRID_PARAMETERS, canonical_point, run_labels

    base = {"aspect": 2, "bx": 2, "beta": 4, "B1": 0.05, "Ly": 5, "walls": "slit", "wall_potential": True,
            "L_factor": 6, "theta0_over_pi": 0.375, "dcm_over_bz": 3, "duration": 3}
    rows = []
    for L, cos in ((6, 0.80), (12, 0.78)):
        point = canonical_point({**base, "L_factor": L})
        rows.append({**point, **_row(4, L, cos, 0.01), "captured": 5, "seeds": 5, "speed": 1.1,
                     "speed_low": 1.0, "speed_high": 1.2})
    costs = [{"labels": run_labels({**base, "L_factor": 6}, s), "wall_s": w} for s, w in enumerate((10.0, 30.0, 20.0))]
    table = markdown(pd.DataFrame(rows)[list(rows[0])], costs)
    lines = table.splitlines()
    assert lines[2].startswith("| 4 | 6 | 5/5 | yes | 0.800 [0.790, 0.810] | +0.020 ± 0.014 |")
    assert lines[2].endswith("| 20 |")  # the median of the three seeds of this point
    assert lines[3].endswith("| ? |")  # no cost record names the Lx = 12 bz point
    assert set(GRID_PARAMETERS) <= set(rows[0])
