"""A study script's run, made as every run of the project is: a scene file, `python -m engine
run`, a run file (and its cost record) read back.

    from studies.road import run_scene
    run, cost = run_scene(scene, directory, "name", threads=1)

The script keeps no run loop of its own: checkpoints, signals, progress and the file format
are the engine's (docs/engine.md).
"""

import pathlib
import subprocess
import sys

REPO = pathlib.Path(__file__).resolve().parents[1]


def launch(command):
    """Run the engine's command line from the repository; its exit status."""
    return subprocess.run(command, cwd=REPO).returncode


def run_scene(scene, directory, name, threads=1, checkpoint_every=0):
    """Run `scene` (an engine Scene) as DIRECTORY/NAME.scene.yaml -> NAME.nc and NAME.cost.json.

    With `checkpoint_every` the engine saves its state that often (NAME.ckpt.npz); a checkpoint
    that exists is continued (the engine refuses one of another scene or engine), so the same
    call finishes an interrupted run to the bytes of the uninterrupted one. The command runs
    through `launch`. Returns (the run file as an xarray Dataset, the cost record); raises
    SystemExit when the engine fails (its message is on stderr).
    """
    from engine import io

    directory = pathlib.Path(directory).resolve()  # absolute: the engine runs from the repository
    directory.mkdir(parents=True, exist_ok=True)
    paths = {suffix: directory / f"{name}.{suffix}" for suffix in ("scene.yaml", "nc", "cost.json", "ckpt.npz")}
    paths["scene.yaml"].write_text(scene.to_yaml())
    command = [sys.executable, "-m", "engine", "run", str(paths["scene.yaml"]), "--out", str(paths["nc"]),
               "--cost", str(paths["cost.json"]), "--threads", str(threads), "--checkpoint", str(paths["ckpt.npz"])]
    if checkpoint_every:
        command += ["--checkpoint-every", str(checkpoint_every)]
    if paths["ckpt.npz"].exists():
        command.append("--resume")
        print(f"continuing {name} from {paths['ckpt.npz']}", flush=True)
    print(f"{name}: python {' '.join(command[1:])}", flush=True)
    status = launch(command)
    if status:
        raise SystemExit(f"python -m engine run {paths['scene.yaml']} failed (exit status {status}): "
                         "its message is above")
    return io.read_run(paths["nc"]), io.read_cost(paths["cost.json"])
