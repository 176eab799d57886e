"""Command line: ``python -m engine run SCENE.yaml --out RUN.nc`` and ``python -m engine bench``."""

import argparse
import logging
import os
import sys
import time
import warnings

log = logging.getLogger("engine")


def _parser():
    p = argparse.ArgumentParser(prog="python -m engine", description=__doc__)
    p.add_argument("--version", action="version", version=f"%(prog)s {_version()}")
    sub = p.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="run a scene and write its netCDF file")
    run.add_argument("scene", help="scene file (YAML)")
    run.add_argument("--out", required=True, help="output netCDF file (appears only when complete)")
    run.add_argument("--threads", type=int, default=None, help="numba threads (default: all cores)")
    run.add_argument("--device", choices=("cpu", "gpu"), default="cpu",
                     help="where the steps run (default: cpu); gpu needs numba-cuda and a CUDA device "
                          "(engine/gpu.py)")
    run.add_argument("--checkpoint-every", type=int, default=0, metavar="N",
                     help="write the full state every N steps (0: never)")
    run.add_argument("--checkpoint", default=None, help="checkpoint file (default: OUT with .ckpt.npz)")
    run.add_argument("--resume", action="store_true",
                     help="continue from the checkpoint (the scene may ask for more steps: the run is extended)")
    run.add_argument("--keep-checkpoint", action="store_true",
                     help="keep the final state as a checkpoint, so that the run can be extended later")
    run.add_argument("--cost", default=None, metavar="FILE",
                     help="also write what the run cost (JSON: wall and CPU seconds, ns per particle-step, "
                          "the first step's compile time) to FILE")
    run.add_argument("--quiet", action="store_true", help="no progress output")
    compile_ = sub.add_parser("compile", help="compile every kernel now (the first run after an engine "
                              "change otherwise pays it)")
    compile_.add_argument("--threads", type=int, default=None, help="numba threads (default: all cores)")
    bench = sub.add_parser("bench", help="measure ns per particle-step and memory bandwidth")
    bench.add_argument("--threads", type=int, default=2, help="numba threads per engine (default 2)")
    bench.add_argument("--quick", action="store_true", help="small boxes, for a smoke test")
    bench.add_argument("--steps", type=int, default=None, help="timed steps per case and repeat")
    bench.add_argument("--repeats", type=int, default=3, help="repeats, alternating the engines (median)")
    bench.add_argument("--against", metavar="REV", default=None,
                       help="also bench git revision REV (a temporary worktree), alternating with this one")
    bench.add_argument("--only", nargs="+", metavar="TEXT", default=None,
                       help="only the cases whose name contains one of these")
    bench.add_argument("--device", choices=("cpu", "gpu"), default="cpu",
                       help="bench the CPU engine (default) or the GPU's (its cases: engine.bench.gpu_cases)")
    return p


def _version():
    from .provenance import engine_version

    return engine_version()


def _fail(message):
    print(f"error: {message}", file=sys.stderr)
    return 2


def _set_threads(threads):
    import numba

    if threads is None:
        return numba.get_num_threads()
    if threads < 1:
        raise ValueError(f"--threads = {threads}: must be at least 1")
    numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))
    return numba.get_num_threads()


def main(argv=None):
    args = _parser().parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(name)s: %(message)s", stream=sys.stderr)
    if args.command == "run":
        return _run(args)
    if args.command == "compile":
        return _compile(args)
    from .bench import run_benchmarks

    if args.threads < 1 or args.repeats < 1:
        return _fail(f"--threads = {args.threads}, --repeats = {args.repeats}: both must be at least 1")
    try:
        run_benchmarks(quick=args.quick, steps=args.steps, threads=args.threads, repeats=args.repeats,
                       against=args.against, only=args.only, device=args.device)
    except RuntimeError as err:
        return _fail(err)
    return 0


def _compile(args):
    from .warmup import warm_up

    try:
        threads = _set_threads(args.threads)
    except ValueError as err:
        return _fail(err)
    started = time.perf_counter()
    print(f"compiling the engine's kernels ({threads} threads; numba caches them for later runs):")
    warm_up(threads)
    print(f"done in {time.perf_counter() - started:.1f} s")
    return 0


def _resumable(checkpoint_meta, scene, ckpt_path, scene_path, device="cpu"):
    """Why the checkpoint cannot continue `scene` (None if it can): another scene, another
    engine or device, or more steps done than the scene asks for. Only run.steps may differ,
    so a run can be extended."""
    from . import SOURCE_HASH
    from .runner import fingerprint_but_steps

    if checkpoint_meta.get("scene_fingerprint") != scene.fingerprint():
        extended = checkpoint_meta.get("scene_fingerprint_but_steps")
        if extended is None or extended != fingerprint_but_steps(scene):
            return (f"checkpoint {ckpt_path} belongs to another scene than {scene_path} "
                    "(only run.steps may differ, to extend a run)")
    if checkpoint_meta.get("step", 0) > scene.run.steps:
        return (f"checkpoint {ckpt_path} is at step {checkpoint_meta['step']}, beyond the scene's "
                f"run.steps = {scene.run.steps}")
    written_on = checkpoint_meta.get("device", "cpu")
    if written_on != device:
        # the two devices round differently: a continuation on the other would be neither's run
        return (f"checkpoint {ckpt_path} was written with --device {written_on}: resume it with "
                f"--device {written_on}")
    made_by = checkpoint_meta.get("engine_source_hash")
    if made_by != SOURCE_HASH:
        # its continuation would be neither engine's run: the bytes would match no rerun
        return (f"checkpoint {ckpt_path} was written by engine source {str(made_by)[:16]}, "
                f"this engine is {SOURCE_HASH[:16]}: delete it to start the run afresh")
    return None


def _prepare(args, held):
    """Every check of the input and of the machine, before any work; returns what the run needs.

    Raises SceneError, CheckpointError, ValueError or OSError with a message naming the
    offending value. The lock on the output, once taken, is appended to `held`.
    """
    from . import resources
    from .checkpoint import default_checkpoint_path, load_checkpoint
    from .scene import load_scene

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        scene = load_scene(args.scene)
    for w in caught:
        print(f"warning: {w.message}", file=sys.stderr)
    if args.checkpoint_every < 0:
        raise ValueError(f"--checkpoint-every = {args.checkpoint_every}: must be >= 0")
    out = os.path.abspath(args.out)
    if os.path.isdir(out):
        raise ValueError(f"--out = {args.out} is a directory: give the run file's name, "
                         f"for example {os.path.join(args.out, 'run.nc')}")
    out_dir = os.path.dirname(out)
    if not os.path.isdir(out_dir):
        raise ValueError(f"--out = {args.out}: directory {out_dir} does not exist")
    resources.check_writable(out_dir, f"--out = {args.out}")
    if args.cost is not None:
        cost = os.path.abspath(args.cost)
        if cost == out or os.path.isdir(cost) or not os.path.isdir(os.path.dirname(cost)):
            raise ValueError(f"--cost = {args.cost}: must name a file in an existing directory, "
                             "other than --out")
        resources.check_writable(os.path.dirname(cost), f"--cost = {args.cost}")
    if args.device == "gpu":
        from .gpu import cuda_module, unsupported

        why = unsupported(scene)
        if why is not None:
            raise ValueError(f"--device gpu cannot run {args.scene}: {why}; run it on the CPU (the default)")
        try:
            cuda_module()
        except RuntimeError as err:
            raise ValueError(str(err)) from None
    held.append(_lock(out))
    ckpt_path = str(args.checkpoint or default_checkpoint_path(args.out))
    resume_from = None
    if args.resume:
        resume_from = load_checkpoint(ckpt_path)  # raises CheckpointError naming the path
        why = _resumable(resume_from[1], scene, ckpt_path, args.scene, args.device)
        if why:
            raise ValueError(why)
    elif os.path.exists(ckpt_path):
        raise ValueError(f"checkpoint {ckpt_path} exists: add --resume to continue that run "
                         "(or extend it, with a larger run.steps), or delete it to start afresh")
    resources.check_memory(scene)
    keeps_checkpoints = args.checkpoint_every > 0 or args.keep_checkpoint
    need = resources.output_bytes(scene) + (2 * resources.checkpoint_bytes(scene) if keeps_checkpoints else 0)
    resources.check_disk(out_dir, need, f"--out = {args.out}")
    threads = _set_threads(args.threads)
    return scene, ckpt_path, resume_from, threads


def _lock(out):
    """An exclusive lock on OUT.lock for the whole run: a second writer of OUT is refused."""
    from filelock import FileLock, Timeout

    lock = FileLock(out + ".lock")
    try:
        lock.acquire(timeout=0)
    except Timeout:
        raise ValueError(f"another run is writing {out} (it holds {out}.lock): wait for it to end, "
                         "or give this one another --out") from None
    return lock


class _StopRequest:
    """SIGINT and SIGTERM ask the run to stop after the current step (a numba kernel cannot
    be interrupted midway); a second signal of either kind stops at once."""

    def __init__(self):
        self.signum = None
        self.runner = None
        self.previous = {}

    def attach(self, runner):
        self.runner = runner
        runner.stop_requested = self.signum  # a signal during the set-up stops before step one

    def __enter__(self):
        import signal

        for sig in (signal.SIGINT, signal.SIGTERM):
            self.previous[sig] = signal.signal(sig, self._handle)
        return self

    def _handle(self, signum, frame):
        if self.signum is not None:
            raise KeyboardInterrupt
        self.signum = signum
        if self.runner is not None:
            self.runner.stop_requested = signum

    def __exit__(self, *exc):
        import signal

        for sig, handler in self.previous.items():
            signal.signal(sig, handler)
        return False


def _resume_command(args):
    words = ["python -m engine run", args.scene, "--out", args.out, "--resume"]
    if args.checkpoint:
        words += ["--checkpoint", args.checkpoint]
    if args.checkpoint_every:
        words += ["--checkpoint-every", str(args.checkpoint_every)]
    if args.device != "cpu":
        words += ["--device", args.device]
    return " ".join(words)


def _run(args):
    from .checkpoint import CheckpointError
    from .scene import SceneError

    held = []  # the output's lock, once taken
    try:
        # everything that can be wrong with the input is checked before any work
        scene, ckpt_path, resume_from, threads = _prepare(args, held)
    except (SceneError, CheckpointError, ValueError, OSError) as err:
        for lock in held:
            lock.release()
        return _fail(err)

    from . import io
    from .runner import Runner

    _say_if_compiling()
    try:
        with _StopRequest() as stop:
            runner = Runner(scene, threads=threads, device=args.device)
            if resume_from is not None:
                runner.restore(*resume_from)
                log.info("resumed at step %d from %s", runner.sim.step, ckpt_path)
            stop.attach(runner)
            runner.run(progress=not args.quiet, checkpoint_every=args.checkpoint_every, checkpoint_path=ckpt_path)
            if runner.stop_requested is not None:
                return _stopped(args, runner, ckpt_path)
            try:
                if args.cost is not None:  # first: a run file that exists comes with its cost
                    io.write_cost(args.cost, runner.cost_record())
                runner.write(args.out)
            except (OSError, RuntimeError) as err:  # netCDF4 reports a full disk as RuntimeError
                if args.cost is not None and os.path.exists(args.cost):
                    os.remove(args.cost)  # no cost record of a run file that is not there
                return _write_failed(args, runner, ckpt_path, err)
            if args.keep_checkpoint:
                runner.save_checkpoint(ckpt_path)
            elif os.path.exists(ckpt_path):
                os.remove(ckpt_path)
    finally:
        held[0].release()  # acquired once, by _prepare
    log.info("wrote %s", args.out)
    return 0


def _say_if_compiling():
    """numba's cache for this engine source is empty on the first run after an engine change:
    say so before the silent minute of compilation (the first step's time is reported after)."""
    from numba.core import config as numba_config

    cache = numba_config.CACHE_DIR
    if not (os.path.isdir(cache) and any(os.scandir(cache))):
        log.info("compiling the engine's kernels: the first run after an engine change takes about a "
                 "minute longer (they are cached in %s; `python -m engine compile` does it ahead)", cache)


def _stopped(args, runner, ckpt_path):
    import signal

    name = signal.Signals(runner.stop_requested).name
    step, steps = runner.sim.step, runner.scene.run.steps
    if args.checkpoint_every or args.keep_checkpoint:
        try:
            runner.save_checkpoint(ckpt_path)
        except OSError as err:
            return _fail(f"{name} at step {step} of {steps}; the checkpoint could not be written ({err})")
        print(f"stopped by {name} at step {step} of {steps}; saved {ckpt_path}; "
              f"continue with: {_resume_command(args)}", file=sys.stderr)
    else:
        print(f"stopped by {name} at step {step} of {steps}; nothing saved "
              "(runs with --checkpoint-every N can be continued)", file=sys.stderr)
    return 128 + runner.stop_requested


def _write_failed(args, runner, ckpt_path, err):
    try:
        runner.save_checkpoint(ckpt_path)
    except OSError as ckpt_err:
        return _fail(f"could not write {args.out} ({err}), nor the checkpoint {ckpt_path} ({ckpt_err}): "
                     "the run is lost")
    return _fail(f"could not write {args.out} ({err}); the finished run's state is in {ckpt_path}: "
                 f"make room and write it with: {_resume_command(args)}")
