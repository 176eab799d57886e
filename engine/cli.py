"""Command line: ``python -m engine run SCENE.yaml --out RUN.nc`` and ``python -m engine bench``."""

import argparse
import logging
import os
import sys
import time
import warnings

import numpy as np

log = logging.getLogger("engine")


def _parser():
    p = argparse.ArgumentParser(prog="python -m engine", description=__doc__)
    sub = p.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="run a scene and write its netCDF file")
    run.add_argument("scene", help="scene file (YAML)")
    run.add_argument("--out", required=True, help="output netCDF file (appears only when complete)")
    run.add_argument("--threads", type=int, default=None, help="numba threads (default: all cores)")
    run.add_argument("--checkpoint-every", type=int, default=0, metavar="N",
                     help="write the full state every N steps (0: never)")
    run.add_argument("--checkpoint", default=None, help="checkpoint file (default: OUT with .ckpt.npz)")
    run.add_argument("--resume", action="store_true", help="continue from the checkpoint")
    run.add_argument("--quiet", action="store_true", help="no progress output")
    bench = sub.add_parser("bench", help="measure ns per particle-step and memory bandwidth")
    bench.add_argument("--threads", type=int, default=2, help="numba threads per engine (default 2)")
    bench.add_argument("--quick", action="store_true", help="small boxes, for a smoke test")
    bench.add_argument("--steps", type=int, default=None, help="timed steps per case and repeat")
    bench.add_argument("--repeats", type=int, default=3, help="repeats, alternating the engines (median)")
    bench.add_argument("--against", metavar="REV", default=None,
                       help="also bench git revision REV (a temporary worktree), alternating with this one")
    bench.add_argument("--only", nargs="+", metavar="TEXT", default=None,
                       help="only the cases whose name contains one of these")
    return p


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
    from .bench import run_benchmarks

    if args.threads < 1 or args.repeats < 1:
        return _fail(f"--threads = {args.threads}, --repeats = {args.repeats}: both must be at least 1")
    try:
        run_benchmarks(quick=args.quick, steps=args.steps, threads=args.threads, repeats=args.repeats,
                       against=args.against, only=args.only)
    except RuntimeError as err:
        return _fail(err)
    return 0


def _run(args):
    from . import SOURCE_HASH
    from .checkpoint import CheckpointError, default_checkpoint_path, load_checkpoint
    from .scene import SceneError, load_scene

    # everything that can be wrong with the input is checked before any work
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            scene = load_scene(args.scene)
        for w in caught:
            print(f"warning: {w.message}", file=sys.stderr)
        if args.checkpoint_every < 0:
            raise ValueError(f"--checkpoint-every = {args.checkpoint_every}: must be >= 0")
        out_dir = os.path.dirname(os.path.abspath(args.out))
        if not os.path.isdir(out_dir):
            raise ValueError(f"--out = {args.out}: directory {out_dir} does not exist")
        ckpt_path = str(args.checkpoint or default_checkpoint_path(args.out))
        resume_from = None
        if args.resume:
            resume_from = load_checkpoint(ckpt_path)  # raises CheckpointError naming the path
            if resume_from[1].get("scene_fingerprint") != scene.fingerprint():
                raise ValueError(f"checkpoint {ckpt_path} belongs to another scene than {args.scene}")
            made_by = resume_from[1].get("engine_source_hash")
            if made_by != SOURCE_HASH:
                # its continuation would be neither engine's run: the bytes would match no rerun
                raise ValueError(f"checkpoint {ckpt_path} was written by engine source {str(made_by)[:16]}, "
                                 f"this engine is {SOURCE_HASH[:16]}: delete it to start the run afresh")
        threads = _set_threads(args.threads)
    except (SceneError, CheckpointError, ValueError, OSError) as err:
        return _fail(err)

    from .runner import Runner

    runner = Runner(scene, threads=threads)
    if resume_from is not None:
        runner.restore(*resume_from)
        log.info("resumed at step %d from %s", runner.sim.step, ckpt_path)
    runner.run(progress=not args.quiet, checkpoint_every=args.checkpoint_every, checkpoint_path=ckpt_path)
    runner.write(args.out)
    if os.path.exists(ckpt_path):
        os.remove(ckpt_path)
    log.info("wrote %s", args.out)
    return 0
