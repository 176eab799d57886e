"""Snakemake script: copy the figures and the summary into the sweep's reference folder (its config's
`reference`, results/reference for the default sweep) and say how they
were made (command, date, machine, engine, the engine's measured speed)."""

import datetime
import os
import platform
import shutil
import statistics
from pathlib import Path

from analysis.aggregate import engines_of_runs, threads_of_runs
from engine.io import read_cost

p = snakemake.params  # noqa: F821 - set by Snakemake
for source, target in zip(snakemake.input.figures, snakemake.output.figures):  # noqa: F821
    shutil.copyfile(source, target)
shutil.copyfile(snakemake.input.summary, snakemake.output.summary)  # noqa: F821

records = [read_cost(path) for path in snakemake.input.costs]  # noqa: F821 - the engine's own records
timed = [c for c in records if c["steps_timed"]]
speeds = [c["ns_per_particle_step"] for c in timed]
seconds = [c["wall_s"] for c in timed]


def cpu_model():
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def repo_relative(path):
    """A config file as the user would type it: relative to the repository when inside it."""
    try:
        return str(Path(path).resolve().relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(path)


sources = [repo_relative(f) for f in p.configfiles if f != "--config"]
if sources == ["config/config.yaml"]:  # the default sweep: the README's gallery
    made_by = "`python -m snakemake --cores 2 reference`"
    origin = "the default: `config/config.yaml`, shown in the README"
else:
    options = " ".join(f"--configfile {f}" for f in sources)
    made_by = f"`python -m snakemake --cores 2 reference {options}`"
    origin = f"`{'`, `'.join(sources)}`"
if "--config" in p.configfiles:
    made_by += " with --config overrides"
lines = [
    f"# Reference figures: {p.name}",
    "",
    f"The figures of a real run of the sweep '{p.name}' ({origin}).",
    "",
    f"- made by: {made_by} (after the sweep itself)",
    f"- date: {datetime.datetime.now(datetime.timezone.utc).strftime('%Y-%m-%d %H:%M UTC')}",
    f"- machine: {platform.node()}, {cpu_model()}, {os.cpu_count()} logical cores, {platform.system()} {platform.release()}",
    f"- engine that made the runs: {engines_of_runs(records)}",
    f"- runs: {p.runs}, {threads_of_runs(records)}",
]
if speeds:
    lines.append(
        f"- engine speed: median {statistics.median(speeds):.1f} ns per particle-step "
        f"(range {min(speeds):.1f}-{max(speeds):.1f}; the config assumed {p.cost_ns}); "
        f"engine time {sum(seconds) / 60:.1f} min in all"
    )
lines += ["", "Regenerate them whenever the physics changes (an engine change reruns every run).", ""]
Path(snakemake.output.readme).write_text("\n".join(lines))  # noqa: F821
