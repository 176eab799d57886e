"""Sweep expansion (analysis/sweep.py): grid points, paths, seeds, initial state, cost, checks."""

import copy
import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from snakemake.utils import validate

from analysis import sweep
from analysis.theory import swim_speed
from engine.scene import scene_from_dict

REPO = Path(__file__).resolve().parents[1]
SCHEMA = str(REPO / "workflow/schemas/config.schema.yaml")


def load_config(name):
    config = yaml.safe_load((REPO / "config" / name).read_text())
    validate(config, SCHEMA)  # fills in the schema's defaults, as the Snakefile does
    return config


@pytest.fixture(scope="module")
def template():
    return yaml.safe_load((REPO / "config/scenes/pair_slit.yaml").read_text())


@pytest.fixture
def default_config():
    return load_config("config.yaml")


def base_point(**changes):
    config = load_config("config.yaml")
    return sweep.canonical_point({**config["base"], **changes})


# --- paths and rounding ------------------------------------------------------------------------


def test_float_noise_does_not_make_a_new_point():
    a = base_point(beta=0.1 + 0.2, theta0_over_pi=np.arange(0, 1, 0.0625)[6])
    b = base_point(beta=0.3, theta0_over_pi=0.375)
    assert sweep.point_path(a) == sweep.point_path(b)
    assert "beta~0.3/" in sweep.point_path(a)


def test_distinct_values_make_distinct_paths():
    assert sweep.point_path(base_point(beta=3.5)) != sweep.point_path(base_point(beta=3.25))


def test_path_is_readable_and_round_trips():
    point = base_point(beta=-4, walls="none", wall_potential=True, theta0_over_pi=0.0625)
    path = sweep.run_path(point, 3)
    assert path.startswith("aspect~2/bx~2/beta~-4/B1~0.15/Ly~5/walls~none/wall_potential~true/")
    assert path.endswith("theta0_over_pi~0.0625/dcm_over_bz~3/duration~5/seed~3")
    parsed, seed_index = sweep.parse_run_path(path)
    assert parsed == point and seed_index == 3


def test_every_runs_scene_is_labelled_with_its_grid_point_and_seed_index(default_config, template):
    table = sweep.expand_sweep(default_config, template)
    for run, row in table.iterrows():
        scene = scene_from_dict(yaml.safe_load(row["scene_yaml"]))
        # the labels as the run file will hold them (booleans as 0/1) give back the planned point
        labels = {name: int(v) if isinstance(v, bool) else v for name, v in scene.labels}
        point, seed_index = sweep.point_of_run(labels)
        assert sweep.run_path(point, seed_index) == run


def test_a_non_integer_slit_width_is_rejected():
    with pytest.raises(sweep.SweepError, match="Ly = 7.5"):
        base_point(Ly=7.5)


def test_engine_seeds_are_deterministic_and_distinct():
    point = base_point()
    seeds = [sweep.engine_seed(point, i) for i in range(20)]
    assert seeds == [sweep.engine_seed(dict(point), i) for i in range(20)]
    assert len(set(seeds)) == 20
    assert sweep.engine_seed(base_point(beta=0), 0) != seeds[0]
    assert all(0 <= s < 2**32 for s in seeds)


# --- studies -----------------------------------------------------------------------------------


def test_product_points_and_fixed_overrides():
    base = load_config("config.yaml")["base"]
    study = {"fixed": {"Ly": 7}, "product": {"beta": [1, 2, 3], "aspect": [2, 3]}, "points": [{"beta": 9}]}
    points = sweep.study_points(base, study)
    assert len(points) == 3 * 2 + 1
    assert all(p["Ly"] == 7 for p in points)
    assert {(p["beta"], p["aspect"]) for p in points[:6]} == {(b, a) for b in (1, 2, 3) for a in (2, 3)}
    assert points[-1]["beta"] == 9 and points[-1]["aspect"] == base["aspect"]


def test_a_point_shared_by_two_studies_is_one_run(default_config):
    config = copy.deepcopy(default_config)
    config["studies"]["more"] = {"product": {"beta": [4, 5]}}
    grid = sweep.expand_points(config)
    assert len(grid) == 15  # the default's 7 beta x 2 aspect ratios, and beta = 5
    shared = grid[sweep.point_path(base_point(beta=4))]
    assert shared["studies"] == ["squirmer_type", "puller_strength_and_aspect_ratio", "more"]


def test_a_study_may_ask_for_more_seeds_and_keeps_the_runs_made_with_fewer(default_config, template):
    config = copy.deepcopy(default_config)
    before = sweep.expand_sweep(config, template)
    validate(config | {"studies": {"more": {"points": [{"beta": 4}], "seeds": 8}}}, SCHEMA)
    config["studies"]["more"] = {"points": [{"beta": 4}], "seeds": 8}  # beta = 4 is in two studies already
    after = sweep.expand_sweep(config, template)
    base = sweep.point_path(base_point(beta=4))
    assert len(after) == len(before) + 3 and (after["point"] == base).sum() == 8  # the most of its studies'
    assert after.loc[before.index, "seed"].equals(before["seed"])  # seeds 0-4: the same runs, kept
    assert "(14 grid points x 5 to 8 seeds)" in sweep.describe(after) and sweep.seeds_text(before) == "5 seeds"
    fewer = copy.deepcopy(default_config)
    fewer["studies"]["squirmer_type"]["seeds"] = 2  # its points are all in the phase diagram's study too
    fewer["studies"]["lonely"] = {"points": [{"beta": 5}], "seeds": 2}  # in no other study
    counts = sweep.expand_sweep(fewer, template).groupby("beta").size()
    assert counts[5.0] == 2 and counts[4.0] == counts[-4.0] == 10  # 5 seeds at each of the two aspect ratios


# --- the initial state and the run length ---------------------------------------------------------


@pytest.mark.parametrize("sixteenths", range(1, 8))
def test_initial_state_is_eqs_59_60(sixteenths):
    point = base_point(theta0_over_pi=sixteenths / 16, aspect=3, bx=3, L_factor=15, Ly=7)
    g = sweep.pair_geometry(point)
    e1, e2 = np.array(g.orientations)
    c1, c2 = np.array(g.positions)
    assert g.bz == 9 and g.box == (135, 7, 135)
    assert np.dot(e1, e2) == pytest.approx(math.cos(sixteenths * math.pi / 16), abs=1e-11)
    assert np.linalg.norm(e1) == pytest.approx(1, abs=1e-11)
    assert c2 - c1 == pytest.approx([3 * 9, 0, 0])
    assert (c1 + c2) / 2 == pytest.approx([135 / 2, 3.5, 135 / 2])
    # the swimmers head towards each other and both along +z
    assert e1[0] > 0 > e2[0] and e1[2] == pytest.approx(e2[2]) and e1[2] > 0


def test_run_length_covers_the_duration_in_sigma_over_u0():
    point = base_point(duration=3, B1=0.05)
    steps, sample_every = sweep.run_length(point, dt=0.02, samples_per_time_unit=20)
    U0, sigma = swim_speed(4, 2, 0.05), 8.0
    # the run ends with a sample, the first one at or past tau = 3
    assert steps % sample_every == 0
    assert steps * 0.02 * U0 / sigma >= 3.0 > (steps - sample_every) * 0.02 * U0 / sigma
    # at least 20 samples per sigma/U0
    assert sample_every * 0.02 * U0 / sigma <= 1 / 20


def test_the_template_is_the_papers_base_scene(template):
    paper = load_config("paper.yaml")
    point = sweep.canonical_point(paper["base"])
    scene = sweep.build_scene(point, template["run"]["seed"], template, paper["sampling"]["samples_per_time_unit"])
    assert scene["box"] == template["box"]
    assert scene["run"] == template["run"]
    assert scene["steric"] == template["steric"]
    for built, written in zip(scene["bodies"], template["bodies"]):
        assert built["position"] == pytest.approx(written["position"])
        assert built["orientation"] == pytest.approx(written["orientation"], abs=1e-11)
        assert {k: built[k] for k in ("bz", "bx", "B1", "beta")} == {k: written[k] for k in ("bz", "bx", "B1", "beta")}


# --- the sweep table and its cost --------------------------------------------------------------


def test_default_sweep_table(default_config, template):
    table = sweep.expand_sweep(default_config, template)
    assert len(table) == 70 and table["point"].nunique() == 14
    assert sorted(table["beta"].unique()) == [-4, 0, 1, 2, 3, 4, 6]
    assert sorted(table["aspect"].unique()) == [1.5, 2]
    assert sweep.swept_parameters(table) == ["aspect", "beta"]
    row = table.iloc[0]  # the base body, bz = 4: a box of 6 bz = 24 and the slit Ly = 5
    assert row["particles"] == 10 * 24 * 5 * 24
    assert table[table["aspect"] == 1.5]["particles"].unique().tolist() == [10 * 18 * 5 * 18]
    ns = default_config["engine"]["cost_ns_per_particle_step"]
    assert row["core_hours"] == pytest.approx(row["steps"] * row["particles"] * ns / 3.6e12)
    text = sweep.describe(table)
    assert "70 runs (14 grid points x 5 seeds)" in text and "core-hours" in text
    done = sweep.describe(table, existing=table.index[:4])
    assert "4 made by this engine already, 66 to make" in done
    on_two = sweep.describe(table, existing=table.index[:4], cores=2)
    left = sweep.wall_minutes(table["core_hours"].iloc[4:], 2, 1)
    assert f"about {left:.0f} min of runs on 2 cores" in on_two


def test_default_sweep_fits_the_30_minute_budget(default_config, template):
    """The default sweep's runs on 2 cores, at the engine speed the config states (measured),
    leave 5 of its 30 minutes for a fresh checkout's compilation and the analysis (README)."""
    table = sweep.expand_sweep(default_config, template)
    threads = default_config["engine"]["threads"]
    assert sweep.wall_minutes(table["core_hours"], 2, threads) < 25


def test_wall_time_packs_runs_onto_the_cores():
    assert sweep.wall_minutes([1.0] * 9, 2, 1) == pytest.approx(5 * 60)
    assert sweep.wall_minutes([1.0] * 8, 2, 1) == pytest.approx(4 * 60)
    assert sweep.wall_minutes([2.0, 1.0, 1.0], 2, 1) == pytest.approx(2 * 60)
    # two-thread runs on 2 cores run one at a time, each on both cores
    assert sweep.wall_minutes([1.0] * 3, 2, 2) == pytest.approx(3 * 30)
    # Snakemake runs a 2-thread rule on a 1-core machine with one thread
    assert sweep.wall_minutes([1.0], 1, 2) == pytest.approx(60)


def test_threads_cost_their_parallel_efficiency(default_config, template):
    config = copy.deepcopy(default_config)
    config["engine"]["threads"] = 2
    config["engine"]["parallel_efficiency"] = 0.5
    one = sweep.expand_sweep(default_config, template)["core_hours"].sum()
    two = sweep.expand_sweep(config, template)["core_hours"].sum()
    assert two == pytest.approx(2 * one)


def test_paper_study_varies_one_thing_at_a_time(template):
    paper = load_config("paper.yaml")
    table = sweep.expand_sweep(paper, template)
    assert table["seed_index"].nunique() >= 5
    base = sweep.canonical_point(paper["base"])
    for path in table["point"].unique():
        point, _ = sweep.parse_run_path(path + "/seed~0")
        changed = {k for k in sweep.GRID_PARAMETERS if point[k] != base[k]}
        # the paper's scans: one parameter, or beta with one other (the phase diagrams), or
        # the slit width Ly = 2 bz at another aspect ratio
        wide_slit = changed == {"aspect", "Ly"} and point["Ly"] == 2 * point["aspect"] * point["bx"]
        assert wide_slit or (len(changed - {"beta"}) <= 1 and len(changed) <= 2), (path, changed)
    betas = set(table["beta"])
    assert {-4, 0, 2, 3, 3.5, 4, 5, 6} <= betas
    assert set(table["aspect"]) == {1, 2, 3, 4}
    assert {7, 9, 12} <= set(table["Ly"])
    assert set(table["theta0_over_pi"]) == {k / 16 for k in range(1, 8)}
    assert set(table["walls"]) == {"slit", "none"}
    assert (table["Ly"] >= 2 * table["bz"]).any()


def test_resources_grow_with_the_run():
    assert sweep.memory_mb(1e6, 400, 1000) == math.ceil(1000 + 4e8 / 2**20)
    assert sweep.runtime_minutes(0.001, 1, 2) == 10  # the floor for short runs
    assert sweep.runtime_minutes(10, 8, 2) == math.ceil(60 * 10 / 8 * 2)


# --- bad input fails before any job, naming the grid point ---------------------------------------


def test_a_body_that_does_not_fit_the_slit_names_the_grid_point(default_config, template):
    config = copy.deepcopy(default_config)
    config["studies"]["narrow"] = {"points": [{"Ly": 4}]}
    with pytest.raises(sweep.SweepError) as error:
        sweep.expand_sweep(config, template)
    message = str(error.value)
    assert "grid point aspect~2/bx~2/beta~4/B1~0.15/Ly~4/" in message
    assert "narrow" in message and "Ly = 4" in message


def test_overlapping_bodies_name_the_grid_point(default_config, template):
    config = copy.deepcopy(default_config)
    config["studies"]["close"] = {"product": {"dcm_over_bz": [0.5]}}
    with pytest.raises(sweep.SweepError, match=r"dcm_over_bz~0\.5/.*overlap"):
        sweep.expand_sweep(config, template)


def test_a_box_too_small_for_periodic_images_is_rejected(default_config, template):
    config = copy.deepcopy(default_config)
    config["studies"]["small"] = {"points": [{"L_factor": 3, "dcm_over_bz": 1.2}]}
    with pytest.raises(sweep.SweepError, match=r"L_factor~3/"):
        sweep.expand_sweep(config, template)


def test_schema_errors_name_the_key_and_the_value(default_config):
    from snakemake.exceptions import WorkflowError

    bad = copy.deepcopy(default_config)
    bad["studies"]["squirmer_type"]["product"]["bx"] = [2, -1]
    with pytest.raises(WorkflowError, match=r"(?s)-1.*\['bx'\]\[1\]"):
        validate(bad, SCHEMA)
    unknown = copy.deepcopy(default_config)
    unknown["base"]["betta"] = 4
    with pytest.raises(WorkflowError, match="betta"):
        validate(unknown, SCHEMA)
    walls = copy.deepcopy(default_config)
    walls["studies"]["squirmer_type"]["product"]["walls"] = ["slit", "periodic"]
    with pytest.raises(WorkflowError, match="periodic"):
        validate(walls, SCHEMA)
