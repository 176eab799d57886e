"""Snakemake script: copy the figures and the summary into results/reference/ and say how they
were made (command, date, machine, engine, the engine's measured speed)."""

import datetime
import os
import platform
import shutil
import statistics
from pathlib import Path

from analysis.sweep import engine_log_speed

p = snakemake.params  # noqa: F821 - set by Snakemake
for source, target in zip(snakemake.input.figures, snakemake.output.figures):  # noqa: F821
    shutil.copyfile(source, target)
shutil.copyfile(snakemake.input.summary, snakemake.output.summary)  # noqa: F821

speeds, seconds = [], []
for log in snakemake.input.engine_logs:  # noqa: F821
    speed = engine_log_speed(log)
    if speed:
        seconds.append(speed[0])
        speeds.append(speed[1])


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
