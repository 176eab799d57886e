"""Every sweep config in config/ is one the workflow accepts: it validates against the sweep
schema (as workflow/rules/common.smk does when Snakemake parses the workflow) and every grid
point builds a scene the engine accepts. A config that fails here would stop `snakemake
--configfile` before any job; this finds it without Snakemake."""

from pathlib import Path

import pytest
import yaml
from snakemake.utils import validate

from analysis import sweep

REPO = Path(__file__).resolve().parents[1]
SCHEMA = REPO / "workflow" / "schemas" / "config.schema.yaml"
# speed_accuracy*.yaml (grids files, the config key speed_accuracy_config) and validation.yaml (the
# config key validation_config) have their own schemas (workflow/schemas/speed_accuracy.schema.yaml,
# validation.schema.yaml)
SWEEP_CONFIGS = sorted(p.name for p in (REPO / "config").glob("*.yaml")
                       if not p.name.startswith("speed_accuracy") and p.name != "validation.yaml")


def test_the_sweep_configs_are_found():
    assert {"config.yaml", "paper.yaml", "box_size.yaml", "run_length.yaml"} <= set(SWEEP_CONFIGS)


@pytest.mark.parametrize("name", SWEEP_CONFIGS)
def test_sweep_config_validates_and_every_grid_point_is_an_engine_scene(name):
    config = yaml.safe_load((REPO / "config" / name).read_text())
    validate(config, str(SCHEMA))  # also fills the schema's defaults, as the workflow does
    template = yaml.safe_load((REPO / config["scene_template"]).read_text())
    table = sweep.expand_sweep(config, template)  # raises SweepError naming a bad point
    # each point's seeds: the config's, or the most its studies ask for
    seeds = {path: max(s.get("seeds", config["seeds"]) for name, s in config["studies"].items() if name in entry["studies"])
             for path, entry in sweep.expand_points(config).items()}
    assert table.groupby("point").size().to_dict() == seeds
    assert (table["steps"] > 0).all() and (table["core_hours"] > 0).all()


@pytest.mark.parametrize("name", SWEEP_CONFIGS)
def test_the_keys_of_the_speed_accuracy_stability_and_validation_targets_default_when_left_out(name):
    config = yaml.safe_load((REPO / "config" / name).read_text())
    for key in ("speed_accuracy_config", "stability_full", "validation_config"):
        config.pop(key, None)
    validate(config, str(SCHEMA))
    assert config["speed_accuracy_config"] == "config/speed_accuracy.yaml" and config["stability_full"] is False
    assert config["validation_config"] == "config/validation.yaml"
    assert (REPO / config["speed_accuracy_config"]).is_file() and (REPO / config["validation_config"]).is_file()
