"""Conservation laws of the SRD and SRD+a collisions and the thermostat."""

import numpy as np
import pytest
from scipy import stats

from engine.simulation import Simulation

from conftest import make_scene


def _cell_moments(sim, v):
    """Per cell of the current grid: momentum, angular momentum about the cell's centre of
    mass, kinetic energy.

    Positions are unwrapped across periodic faces independently of the engine: a particle
    belongs to the cell floor(x - s) (mod L), and its image nearest to that cell is used.
    """
    ncx, ncy, _ = sim.geometry.ncx, sim.geometry.ncy, sim.geometry.ncz
    shift = sim.grid_shift
    out = []
    for c in range(sim.geometry.ncells):
        idx = np.arange(sim.cell_start[c], sim.cell_start[c + 1])
        if len(idx) == 0:
            out.append((np.zeros(3), np.zeros(3), 0.0))
            continue
        ix, iy, iz = c % ncx, (c // ncx) % ncy, c // (ncx * ncy)
        corner = np.array([ix, iy, iz]) + shift
        r = sim.x[idx] - corner
        r -= sim.box * np.round((r - 0.5) / sim.box)  # nearest image of the cell's centre
        vv = v[idx]
        r_cm = r.mean(axis=0)
        p = vv.sum(axis=0)
        L = np.cross(r - r_cm, vv - vv.mean(axis=0)).sum(axis=0)
        out.append((p, L, 0.5 * (vv ** 2).sum()))
    return out


def test_cells_hold_the_particles_of_their_shifted_grid():
    """The storage is in cell order: the rows of cell c are its particles, c = floor(x - s)."""
    sim = Simulation(make_scene(box=(5, 4, 6), collision="srd+a"))
    for _ in range(3):
        sim.do_step()
    g, s = sim.geometry, sim.grid_shift
    i = np.floor(np.mod(sim.x - s, sim.box)).astype(int)
    expected = (i[:, 2] * g.ncy + i[:, 1]) * g.ncx + i[:, 0]
    owner = np.repeat(np.arange(g.ncells), np.diff(sim.cell_start))
    assert np.array_equal(owner, expected)


@pytest.mark.parametrize("rule", ["srd", "srd+a"])
def test_total_momentum_conserved_every_step(rule):
    sim = Simulation(make_scene(box=(6, 5, 7), collision=rule))
    sim.v += np.array([0.3, -0.2, 0.1])  # a nonzero total momentum to compare against
    p0 = sim.momentum()
    for _ in range(25):
        sim.do_step()
        p = sim.momentum()
        assert np.linalg.norm(p - p0) <= 1e-12 * np.linalg.norm(p0)


def test_srd_plus_a_conserves_angular_momentum_of_every_cell():
    # a small periodic box: a third of the cells straddle a periodic face
    sim = Simulation(make_scene(box=(3, 4, 5), collision="srd+a", density=6))
    for _ in range(3):
        sim.do_step()
    assert_collision_keeps_every_cells_momenta(sim)


def assert_collision_keeps_every_cells_momenta(sim):
    """Collide sim's current step in place: every cell keeps its momentum and angular momentum
    (1e-12), and some cell's energy changes (SRD+a exchanges it: the moments compared did move)."""
    before = _cell_moments(sim, sim.v.copy())
    sim.collide_in_place()
    after = _cell_moments(sim, sim.v)
    changed = 0
    for (p0, L0, e0), (p1, L1, e1) in zip(before, after):
        assert np.allclose(p1, p0, rtol=0, atol=1e-12)
        assert np.allclose(L1, L0, rtol=0, atol=1e-12)
        changed += not np.isclose(e1, e0)
    assert changed > 0


def test_plain_srd_conserves_energy_of_every_cell_but_not_angular_momentum():
    sim = Simulation(make_scene(box=(4, 4, 4), collision="srd"))
    before = _cell_moments(sim, sim.v.copy())
    sim.collide_in_place()
    after = _cell_moments(sim, sim.v)
    dL = [np.linalg.norm(a[1] - b[1]) for a, b in zip(after, before)]
    for (p0, _, e0), (p1, _, e1) in zip(before, after):
        assert np.allclose(p1, p0, atol=1e-12)
        assert e1 == pytest.approx(e0, rel=1e-12, abs=1e-12)
    assert max(dL) > 1e-3  # plain SRD does change the cells' angular momenta


@pytest.mark.filterwarnings("ignore:fluid.density")
@pytest.mark.parametrize("keep_every", [1, 2, 4])
def test_sparse_cells_stay_finite_and_conserve_momenta(keep_every):
    # densities 1, 0.5, 0.25: most cells hold 0, 1, 2 or 3 particles, whose inertia
    # tensors are zero or singular; SRD+a must neither divide by zero nor lose momenta
    sim = Simulation(make_scene(box=(10, 10, 10), collision="srd+a", density=1))
    keep = np.arange(sim.n_particles) % keep_every == 0
    sim.replace_particles(sim.x[keep], sim.v[keep])
    before = _cell_moments(sim, sim.v.copy())
    sim.collide_in_place()
    assert np.all(np.isfinite(sim.v))
    after = _cell_moments(sim, sim.v)
    for (p0, L0, _), (p1, L1, _) in zip(before, after):
        assert np.allclose(p1, p0, atol=1e-12) and np.allclose(L1, L0, atol=1e-12)


def test_thermostat_brings_a_hot_fluid_to_kT():
    sim = Simulation(make_scene(box=(10, 10, 10), thermostat="mbs", kT=1.0))
    sim.v *= 2.0  # kT = 4
    for _ in range(5):
        sim.do_step()
    temps = []
    for _ in range(40):
        sim.do_step(sample=True)
        temps.append(sim.temperature())
    # 10^4 particles: the estimator's relative spread per sample is ~ sqrt(2/(3N)) = 0.8 %
    assert np.mean(temps) == pytest.approx(1.0, abs=0.005)


def test_velocities_are_maxwell_boltzmann():
    sim = Simulation(make_scene(box=(10, 10, 10), thermostat="mbs", kT=1.5))
    for _ in range(30):
        sim.do_step()
    v = sim.v - sim.v.mean(axis=0)
    for a in range(3):
        assert stats.kstest(v[:, a] / np.sqrt(1.5), "norm").pvalue > 1e-3
    speed = np.linalg.norm(v, axis=1) / np.sqrt(1.5)
    assert stats.kstest(speed, "maxwell").pvalue > 1e-3


@pytest.mark.parametrize("collision, thermostat", [("srd+a", "mbs"), ("srd", "none"), ("srd+a", "none")])
def test_rules_of_listed_cells_are_those_of_the_exact_path_and_of_a_block(collision, thermostat):
    """`block_rules` given its cells as a list (the body cells' path) gives, cell by cell, the
    rule of the exact scalar samplers (`cell_rule_exact`, which body cells took before), and
    for a list of consecutive cells the rule of the block that starts at the first."""
    from engine.cell_sums import NSUMS, add_particle
    from engine.collision import BLOCK_CELLS as B, NRULE, R_KAPPA, block_rules, cell_rule_exact

    fluid = Simulation(make_scene(box=(4, 4, 4), collision=collision, thermostat=thermostat)).params
    rng = np.random.default_rng(7)
    sums = np.zeros(NSUMS * B)
    counts = rng.poisson(6.0, B)
    counts[:5] = [0, 1, 2, 3, 2]  # cells that do not collide, and pairs (singular inertia)
    for j, n in enumerate(counts):
        for u, v in zip(rng.random((n, 3)), rng.normal(size=(n, 3))):
            add_particle(sums, j, B, *u, *v)
    for step in (1, 2, 3):
        cells = np.sort(rng.choice(10**6, B, replace=False)).astype(np.int64)
        listed = np.zeros(NRULE * B)
        block_rules(sums, listed, np.zeros(B, dtype=np.uint32), B, cells, step, fluid)
        exact = np.zeros(NRULE * B)
        for j in range(B):
            cell_rule_exact(sums, exact, j, B, cells[j], step, fluid)
        kappa = listed[R_KAPPA * B:(R_KAPPA + 1) * B]
        assert np.array_equal(kappa, exact[R_KAPPA * B:(R_KAPPA + 1) * B])
        assert np.array_equal(kappa < 0, counts < 2)  # empty cells and lone particles do not collide
        collides = np.tile(kappa >= 0, NRULE)  # the fields of a cell that does not collide are not read
        assert np.array_equal(listed[collides], exact[collides])
        first = 1000 * step
        block = np.zeros(NRULE * B)
        block_rules(sums, block, np.zeros(B, dtype=np.uint32), B, first, step, fluid)
        consecutive = np.zeros(NRULE * B)
        block_rules(sums, consecutive, np.zeros(B, dtype=np.uint32), B, np.arange(first, first + B), step, fluid)
        assert np.array_equal(block, consecutive, equal_nan=True)  # (an empty cell's v_cm is 0/0)
