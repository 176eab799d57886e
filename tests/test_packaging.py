"""What a non-editable install gets: a wheel built from the source tree holds every file of the
engine and analysis packages, the non-Python ones included (the scene schema, the figure style:
package data that setuptools leaves out unless pyproject.toml names it), the console command and
the optional extras. And CI runs exactly the README's test commands."""

import importlib.util
import re
import shlex
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
PACKAGES = ("engine", "analysis")
CACHE_SUFFIXES = {".pyc", ".pyo", ".nbi", ".nbc"}  # Python's and numba's caches


def package_files() -> list[str]:
    """The packages' files, relative to the repository: those git tracks or would add (so caches,
    run outputs and other ignored files stay out, and a new data file counts before its commit)."""
    try:
        listed = subprocess.run(
            ["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard", "--", *PACKAGES],
            cwd=REPO, capture_output=True, text=True, check=True,
        ).stdout.split("\0")  # fmt: skip
    except (OSError, subprocess.CalledProcessError):  # not a git checkout
        listed = [str(p.relative_to(REPO)) for name in PACKAGES for p in (REPO / name).rglob("*") if "__pycache__" not in p.parts]
    return sorted(f for f in listed if f and (REPO / f).is_file() and Path(f).suffix not in CACHE_SUFFIXES)


def can_build_wheels_offline() -> bool:
    """setuptools >= 70.1 builds wheels itself; older ones need the `wheel` package."""
    if importlib.util.find_spec("setuptools") is None:
        return False
    from importlib.metadata import version

    major, minor = (int(x) for x in re.findall(r"\d+", version("setuptools"))[:2])
    return (major, minor) >= (70, 1) or importlib.util.find_spec("wheel") is not None


def test_the_packages_have_data_files():
    data = [f for f in package_files() if not f.endswith(".py")]
    assert {"engine/scene.schema.json", "analysis/style.mplstyle"} <= set(data)


@pytest.mark.skipif(not can_build_wheels_offline(), reason='needs setuptools >= 70.1 (pip install -e ".[test]")')
def test_the_wheel_holds_every_package_file_and_the_console_command(tmp_path):
    # built from a copy, so that setuptools' build/ and *.egg-info stay out of the checkout
    source = tmp_path / "source"
    files = package_files()
    for name in [*files, "pyproject.toml", "README.md"]:
        (source / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(REPO / name, source / name)
    built = tmp_path / "wheel"
    result = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "--no-index",
         "--disable-pip-version-check", "-q", "-w", str(built), str(source)],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert result.returncode == 0, (result.stdout + result.stderr)[-3000:]
    (wheel,) = built.glob("squirmer_mpc-*.whl")
    with zipfile.ZipFile(wheel) as archive:
        names = set(archive.namelist())
        dist_info = next(n.split("/")[0] for n in names if n.split("/")[0].endswith(".dist-info"))
        entry_points = archive.read(f"{dist_info}/entry_points.txt").decode()
        metadata = archive.read(f"{dist_info}/METADATA").decode()
    missing = [f for f in files if f not in names]
    assert not missing, f"not in the wheel (add them to [tool.setuptools.package-data]): {missing}"
    assert re.search(r"^squirmer-mpc = engine\.cli:main$", entry_points, re.MULTILINE)
    for extra in ("workflow", "slurm", "test"):
        assert f"Provides-Extra: {extra}" in metadata
    requires = re.findall(r"^Requires-Dist: (.*)$", metadata, re.MULTILINE)
    core = [r for r in requires if "extra ==" not in r]
    assert any(r.startswith("filelock") for r in core)
    assert not any(r.startswith(("snakemake", "pytest")) for r in core)  # extras only


def readme_test_commands() -> list[str]:
    """The commands under `# the tests (what CI runs)` in the README."""
    lines = (REPO / "README.md").read_text().splitlines()
    start = lines.index("# the tests (what CI runs)") + 1
    commands = []
    for line in lines[start:]:
        if not line.strip() or line.startswith(("#", "```")):
            break
        commands.append(line)
    return commands


def test_ci_runs_exactly_the_readme_test_commands():
    commands = readme_test_commands()
    assert commands and any("pytest" in c for c in commands)
    assert any(shlex.split(c)[:3] == ["python", "-m", "venv"] for c in commands)  # CI sets up a fresh environment
    script = [line for line in (REPO / ".ci" / "run").read_text().splitlines() if line.strip() and not line.startswith("#")]
    setup = {"set -euo pipefail", 'cd "$(dirname "$0")/.."'}
    assert [line for line in script if line not in setup] == commands
