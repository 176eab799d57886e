"""The layers import downwards only: the engine knows nothing of the workflow and of the
analysis beyond its formulas (analysis.theory, which a warning may share), and the analysis
nothing of Snakemake (checked on the sources' syntax trees, so imports inside functions count
too)."""

import ast
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


def imported_modules(source: str, package: str) -> set[str]:
    """Dotted names of every module `source` imports; a relative import is `package`'s."""
    names = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            names |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom):
            names.add(package if node.level else node.module)
    return names


def imported_packages(source: str, package: str) -> set[str]:
    """Top-level names of every module `source` imports."""
    return {name.split(".")[0] for name in imported_modules(source, package)}


def sources(package: str) -> list[Path]:
    return sorted((REPO / package).rglob("*.py"))


def _forbidden(path: Path, names: set[str]) -> set[str]:
    return imported_packages(path.read_text(), path.relative_to(REPO).parts[0]) & names


@pytest.mark.parametrize("path", sources("engine"), ids=lambda p: str(p.relative_to(REPO)))
def test_the_engine_imports_neither_the_workflow_nor_the_analysis_beyond_its_formulas(path):
    forbidden = _forbidden(path, {"workflow", "snakemake", "matplotlib", "benchmarks", "studies"})
    analysis = {name for name in imported_modules(path.read_text(), "engine")
                if name.split(".")[0] == "analysis" and not name.startswith("analysis.theory")}
    assert not forbidden | analysis, f"{path.relative_to(REPO)} imports {sorted(forbidden | analysis)}"


@pytest.mark.parametrize("path", sources("analysis"), ids=lambda p: str(p.relative_to(REPO)))
def test_the_analysis_does_not_import_snakemake_or_the_workflow(path):
    forbidden = _forbidden(path, {"workflow", "snakemake", "benchmarks", "studies"})
    assert not forbidden, f"{path.relative_to(REPO)} imports {sorted(forbidden)}"


WORKFLOW_SOURCES = sorted((REPO / "workflow").rglob("*.py")) + sorted((REPO / "workflow").rglob("*.smk")) + [
    REPO / "Snakefile"]


@pytest.mark.parametrize("path", WORKFLOW_SOURCES, ids=lambda p: str(p.relative_to(REPO)))
def test_the_workflow_runs_the_engine_only_through_engine_run(path):
    """Every run of the workflow is `python -m engine run SCENE --out RUN.nc`: no rule or script
    steps a Simulation in its own process (Snakefile and .smk files are Python with rules, so
    their imports are read from the text)."""
    text = path.read_text()
    drivers = {"engine.simulation", "engine.runner"}
    if path.suffix == ".py":
        found = imported_modules(text, "workflow") & drivers
    else:
        found = {name for name in drivers if f"import {name}" in text or f"from {name} import" in text
                 or f"from {name.rsplit('.', 1)[0]} import {name.rsplit('.', 1)[1]}" in text}
    assert not found, f"{path.relative_to(REPO)} imports {sorted(found)}"


def test_the_check_sees_imports_inside_functions_and_relative_ones():
    source = "import numpy as np\ndef f():\n    from analysis.theory import swim_speed\n    from . import rng\n"
    assert imported_packages(source, "engine") == {"numpy", "analysis", "engine"}
    assert imported_modules(source, "engine") == {"numpy", "analysis.theory", "engine"}
