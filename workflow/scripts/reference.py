"""Snakemake script: copy the figures and the summary into results/reference/ and say how they
were made (command, date, machine, engine, the engine's measured speed)."""

import datetime
import os
import platform
import shutil
import statistics
from pathlib import Path

from engine.io import read_cost

p = snakemake.params  # noqa: F821 - set by Snakemake
for source, target in zip(snakemake.input.figures, snakemake.output.figures):  # noqa: F821
    shutil.copyfile(source, target)
shutil.copyfile(snakemake.input.summary, snakemake.output.summary)  # noqa: F821

costs = [read_cost(path) for path in snakemake.input.costs]  # noqa: F821 - the engine's own records
costs = [c for c in costs if c["steps_timed"]]
speeds = [c["ns_per_particle_step"] for c in costs]
seconds = [c["wall_s"] for c in costs]


def cpu_model():
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


lines = [
    f"# Reference figures: {p.name}",
    "",
    f"The figures of a real run of the sweep '{p.name}' (the default: `config/config.yaml`), shown in the README.",
    "",
    "- made by: `python -m snakemake --cores 2 reference` (after the sweep itself)",
    f"- date: {datetime.datetime.now(datetime.timezone.utc).strftime('%Y-%m-%d %H:%M UTC')}",
    f"- machine: {platform.node()}, {cpu_model()}, {os.cpu_count()} logical cores, {platform.system()} {platform.release()}",
    f"- engine: {p.engine}",
    f"- runs: {p.runs}, {p.threads} thread(s) each",
]
if speeds:
    lines.append(
        f"- engine speed: median {statistics.median(speeds):.1f} ns per particle-step "
        f"(range {min(speeds):.1f}-{max(speeds):.1f}; the config assumed {p.cost_ns}); "
        f"engine time {sum(seconds) / 60:.1f} min in all"
    )
lines += ["", "Regenerate them whenever the physics changes (an engine change reruns every run).", ""]
Path(snakemake.output.readme).write_text("\n".join(lines))  # noqa: F821
