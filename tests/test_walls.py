"""Slit walls: bounce-back, ghost particles, confinement."""

import math

import numpy as np
import pytest
from numba import njit

from engine import walls
from engine.cell_sums import NSUMS
from engine.geometry import make_geometry, wall_fraction
from engine.simulation import Simulation

from conftest import make_scene


@njit(cache=True)
def _ghost_statistics(geom, density, kT, seed, steps):
    """Ghosts drawn in all cut cells of a grid over many steps, against the expected count.

    The grid shift along y varies over steps as in a run, so every cut fraction occurs.
    """
    sums = np.empty(NSUMS)
    count = 0.0
    expected = 0.0
    sum_v = np.zeros(3)
    sum_v2 = 0.0
    ncx, ncy, ncz = geom.ncx, geom.ncy, geom.ncz
    for step in range(steps):
        shift_y = (step * 0.6180339887498949) % 1.0
        for iz in range(ncz):
            for iy in (0, ncy - 1):
                fraction = wall_fraction(iy, shift_y, geom)
                for ix in range(ncx):
                    c = (iz * ncy + iy) * ncx + ix
                    sums[:] = 0.0
                    e = math.exp(-density * fraction)
                    walls.add_wall_ghosts(sums, 0, 1, c, iy, shift_y, geom, density, kT, seed, step,
                                          np.array([e, e]))
                    count += sums[0]
                    expected += density * fraction
                    sum_v += sums[1:4]
                    sum_v2 += sums[22]
    return count, expected, sum_v, sum_v2


def test_ghosts_fill_the_wall_part_of_cut_cells_at_the_fluid_density():
    # all sides differ, so a mix-up of the wall's area (Lx*Ly instead of Lx*Lz) would show
    lx, ly, lz = 7, 5, 11
    count, expected, sum_v, sum_v2 = _ghost_statistics(make_geometry((lx, ly, lz), True), 10.0, 1.3, 3, 400)
    # expected = density x wall volume of the cut layers = 10 * Lx * Lz * 1 per step
    assert expected == pytest.approx(10.0 * lx * lz * 400, rel=1e-9)
    # Poisson: relative standard error 1/sqrt(count) ~ 0.2 %
    assert count == pytest.approx(expected, rel=5 / np.sqrt(expected))
    assert np.all(np.abs(sum_v / count) < 5 * np.sqrt(1.3 / count))
    assert sum_v2 / (3 * count) == pytest.approx(1.3, rel=5 * np.sqrt(2 / (3 * count)))


@pytest.mark.parametrize("shift_y, iy, expected", [(0.25, 0, 0.75), (0.25, 5, 0.25), (0.0, 0, 1.0),
                                                    (0.0, 5, 0.0), (0.25, 2, 0.0)])
def test_wall_fraction_of_cell_layers(shift_y, iy, expected):
    assert wall_fraction(iy, shift_y, make_geometry((4, 5, 4), True)) == pytest.approx(expected)


@njit(cache=True)
def _bounce(x, v, h, f, ly):
    """Free flight of one step, then the wall's bounce-back (the streaming's order)."""
    for a in range(3):
        x[0, a] += v[0, a] * h + 0.5 * f[a] * h * h
        v[0, a] += f[a] * h
    x[0, 0], x[0, 1], x[0, 2], v[0, 0], v[0, 1], v[0, 2] = walls.bounce_back(
        x[0, 0], x[0, 1], x[0, 2], v[0, 0], v[0, 1], v[0, 2], h, f[0], f[2], ly)


def test_bounce_back_reverses_the_velocity_at_the_crossing_point():
    h, ly = 0.1, 5.0
    x = np.array([[1.0, 0.02, 2.0]])
    v = np.array([[0.5, -0.6, 0.3]])
    _bounce(x, v, h, np.zeros(3), ly)
    # hits y = 0 at t* = 0.02/0.6, then flies back for h - t*
    t_hit = 0.02 / 0.6
    expected_x = np.array([1.0, 0.02, 2.0]) + np.array([0.5, -0.6, 0.3]) * (2 * t_hit - h)
    assert np.allclose(x[0], expected_x, atol=1e-15)
    assert np.allclose(v[0], [-0.5, 0.6, -0.3])


def test_bounce_back_with_a_force_along_the_wall():
    h, ly, g = 0.1, 5.0, 0.7
    x = np.array([[1.0, 4.99, 2.0]])
    v = np.array([[0.2, 0.4, 0.0]])
    _bounce(x, v, h, np.array([g, 0.0, 0.0]), ly)
    t_hit = 0.01 / 0.4
    v_hit = 0.2 + g * t_hit
    rest = h - t_hit
    x_hit = 1.0 + 0.2 * t_hit + 0.5 * g * t_hit ** 2
    assert x[0, 0] == pytest.approx(x_hit - v_hit * rest + 0.5 * g * rest ** 2, abs=1e-14)
    assert v[0, 0] == pytest.approx(-v_hit + g * rest, abs=1e-14)
    assert x[0, 1] == pytest.approx(ly - 0.4 * rest, abs=1e-14)


def test_particles_stay_between_the_walls():
    sim = Simulation(make_scene(box=(6, 3, 5), walls="slit", dt=0.1, thermostat="mbs",
                                force=[0.05, 0.0, 0.0]))
    for _ in range(60):
        sim.do_step()
        assert sim.x[:, 1].min() >= 0.0 and sim.x[:, 1].max() <= 3.0


def test_force_normal_to_the_walls_is_refused():
    with pytest.raises(ValueError, match="fluid.force"):
        Simulation(make_scene(box=(6, 3, 5), walls="slit", force=[0.0, 0.1, 0.0]))


@pytest.mark.parametrize("density", [10.0, 150.0, 900.0])
def test_batched_wall_ghosts_give_the_sums_of_the_one_at_a_time_path_to_the_last_bit(density):
    """`add_block_wall_ghosts` (the fluid pass's path: ghosts drawn in vector loops, batches of
    walls.GHOST_BATCH) against `add_wall_ghosts` cell by cell, on top of nonzero sums. At
    density 150 a block's ghosts fill several batches; at 900 one cell alone overflows a batch
    and takes the one-at-a-time path."""
    geom = make_geometry((16, 4, 8), True)
    rng_np = np.random.default_rng(5)
    B = 128
    e_shift = 0.37
    wall_exp = np.array([math.exp(-density * wall_fraction(0, e_shift, geom)),
                         math.exp(-density * wall_fraction(geom.ncy - 1, e_shift, geom))])
    cut = [c for c in range(geom.ncells) if (c // geom.ncx) % geom.ncy in (0, geom.ncy - 1)]
    cells = np.array(cut[:100])
    cols = rng_np.permutation(B)[:len(cells)]
    start = rng_np.normal(size=NSUMS * B)
    batched = start.copy()
    scratch = walls.ghost_scratch(B)
    scratch.cells[:len(cells)] = cells
    scratch.layers[:len(cells)] = (cells // geom.ncx) % geom.ncy
    scratch.cols[:len(cells)] = cols
    for step in (0, 7):
        walls.add_block_wall_ghosts(batched, B, len(cells), e_shift, geom, density, 1.3, np.uint32(11), step,
                                    wall_exp, scratch)
    one_at_a_time = start.copy()
    for step in (0, 7):
        for c, j in zip(cells, cols):
            walls.add_wall_ghosts(one_at_a_time, j, B, c, (c // geom.ncx) % geom.ncy, e_shift, geom, density,
                                  1.3, np.uint32(11), step, wall_exp)
    assert not np.array_equal(one_at_a_time, start)
    np.testing.assert_array_equal(batched, one_at_a_time)
