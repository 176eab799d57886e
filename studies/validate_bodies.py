"""Long validations of the engine's spheroids against theory; prints the numbers of
docs/records/validation_bodies.md and keeps the raw samples in results/validation_bodies/.

    python studies/validate_bodies.py equipartition --bx 2 --box 24 --steps 20000
    python studies/validate_bodies.py orientation --bz 2 --bx 1 --box 12 --steps 100000
    python studies/validate_bodies.py orientation --bz 6 --bx 3 --box 26 --steps 1000000 \
        --sample-every 10 --chunk-steps 20000                 # checkpointed: rerun to continue
    python studies/validate_bodies.py swim --bz 6 --bx 3 --B1 0.05 --beta 0 --box 26 --steps 10000
    python studies/validate_bodies.py flow --bz 6 --bx 3 --B1 0.05 --beta 0 --box 30 --steps 10000
    python studies/validate_bodies.py report NAME [NAME ...] # re-analyse saved runs
    python studies/validate_bodies.py report --combine NAME NAME  # runs of one body pooled over seeds
    python studies/validate_bodies.py figure4 NAME [NAME ...] --fit-lags 100 --max-lag-time 2000
                                                              # <e(t).e(0)> of saved runs (Fig. 4)
    python studies/validate_bodies.py figure5 NAME [NAME ...]   # <e.U>/B1 against e of swim runs (Fig. 5)
    python studies/validate_bodies.py figure6 NAME [NAME ...] --bin 1   # flow field of runs (Fig. 6)

Each run is `python -m engine run` of a scene file written beside its results
(results/validation_bodies/TAG.scene.yaml -> TAG.nc, TAG.cost.json; the body recorded every
--sample-every steps, nothing of the fluid but, for the flow kind, the body-frame flow field
of the scene's run.flow_field: a snapshot every --fluid-every steps after --discard); its
trace is read from the run file and saved as TAG.npz (and TAG_flow.npz) with TAG.json for the
reports and figures. With --chunk-steps the engine checkpoints (TAG.ckpt.npz) and the same
command continues an interrupted run.

`--threads 1` is the default: on the loaded 2-core machine one thread ran 2-4 times faster
than two (a parallel region stalls whenever another process holds a core).
"""

import argparse
import dataclasses
import json
import math
import pathlib
import sys
import time
import warnings

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))

from analysis import bodies_validation as bv  # noqa: E402
from analysis.theory import srd_viscosity, swim_speed  # noqa: E402
from studies.road import run_scene  # noqa: E402
from engine import provenance  # noqa: E402

OUT = pathlib.Path(__file__).resolve().parents[1] / "results" / "validation_bodies"  # --out-dir


def make_scene(args, B1=0.0, beta=0.0, orientation=(0.0, 0.0, 1.0), flow_extent=None):
    """The run's scene: one body at the centre of a periodic box, recorded every
    --sample-every steps, nothing of the fluid (`run.record`) but, with `flow_extent`, its
    flow field on a grid of that extent (`run.flow_field`)."""
    from engine.scene import scene_from_dict

    L = args.box
    body = {"bz": args.bz, "bx": args.bx, "B1": B1, "beta": beta, "position": [L / 2] * 3,
            "orientation": list(orientation)}
    run = {"steps": args.steps, "seed": args.seed, "sample_every": args.sample_every, "record": ["bodies"]}
    if flow_extent is not None:
        run["flow_field"] = {"extent": flow_extent, "spacing": 0.5, "every": args.fluid_every,
                             "after": args.discard, "block_samples": 50}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # bx < 3 warns about resolution: that is what we measure
        return scene_from_dict({"box": [L, L, L], "walls": "none",
                                "fluid": {"density": 10, "collision": args.collision, "angle": 130, "dt": 0.02,
                                          "thermostat": "mbs"},
                                "run": run,
                                "bodies": [body]})


def body_orientation(B1):
    """A squirmer starts along (1, 0, 1), off the grid's axes; a passive body along z."""
    return (1.0, 0.0, 1.0) if B1 else (0.0, 0.0, 1.0)


def run(args, tag, B1=0.0, beta=0.0, checkpoint_every=0, flow_extent=None):
    """The run through the engine's command line (`studies.road.run_scene`: OUT/TAG.scene.yaml
    -> TAG.nc, TAG.cost.json; checkpoints every `checkpoint_every` steps, continued by the same
    command), and the body's trace read from the run file. Returns the trace, the engine's
    wall seconds of the (last attempt's) steps and the flow field (with `flow_extent`, else None)."""
    print(f"{args.kind}: bz={args.bz} bx={args.bx} B1={B1} beta={beta} box={args.box}^3 steps={args.steps} "
          f"seed={args.seed} threads={args.threads}", flush=True)
    scene = make_scene(args, B1, beta, orientation=body_orientation(B1), flow_extent=flow_extent)
    run_file, cost = run_scene(scene, OUT, tag, args.threads, checkpoint_every)
    wall = cost["first_step_s"] + cost["wall_s"]
    print(f"  {wall / 60:.1f} min wall, {cost['ns_per_particle_step']:.1f} ns per particle-step", flush=True)
    flow = bv.BodyFrameFlowField.from_run(run_file) if flow_extent is not None else None
    return bv.trace_of_run(run_file), wall, flow


def meta(args, wall, **extra):
    return {"engine": ENGINE_VERSION, "kind": args.kind, "collision": args.collision, "bz": args.bz, "bx": args.bx,
            "box": args.box, "steps": args.steps,
            "seed": args.seed, "sample_every": args.sample_every, "threads": args.threads,
            "discard": args.discard, "wall_s": wall, "date": time.strftime("%Y-%m-%d"), **extra}


def save(name, trace, info, flow=None):
    OUT.mkdir(parents=True, exist_ok=True)
    trace.save(OUT / f"{name}.npz")
    (OUT / f"{name}.json").write_text(json.dumps(info, indent=1))
    if flow is not None:
        flow.save(OUT / f"{name}_flow.npz")
    print(f"  saved {OUT / name}.npz", flush=True)


def run_info(name):
    """The parameters and cost a saved run recorded (NAME.json)."""
    return json.loads((OUT / f"{name}.json").read_text())


def saved_trace(name, info):
    """A saved run's body trace (NAME.npz) after its equilibration (`info["discard"]`)."""
    return bv.BodyTrace.load(OUT / f"{name}.npz").after(info["discard"])


def report(name):
    info = run_info(name)
    if info.get("report_steps"):  # a prefix: what the slow test of the same scene sees
        trace = bv.BodyTrace.load(OUT / f"{name}.npz")
        n = info["report_steps"] // info["sample_every"]
        trace = dataclasses.replace(trace, **{k: getattr(trace, k)[:n] for k in
                                              ("time", "position", "velocity", "omega_body", "axis")})
        trace = trace.after(info["discard"])
    else:
        trace = saved_trace(name, info)
    kind = info["kind"]
    done = f" (done: {info['steps_done']})" if info.get("steps_done", info["steps"]) < info["steps"] else ""
    print(f"== {name}: {kind}, bz={info['bz']} bx={info['bx']} box={info['box']} steps={info['steps']}{done} "
          f"({info['wall_s'] / 60:.1f} min, {info['date']}, engine {info.get('engine', 'unrecorded')})")
    if kind in ("equipartition", "orientation"):  # a passive body's trace holds both
        print_equipartition(bv.equipartition(trace, n_blocks=20))
    if kind == "orientation":
        dt = float(trace.time[1] - trace.time[0])
        if info.get("collision", "srd+a") == "srd":
            references = [(f"eta {viscosity_of(info):.2f}, the SRD formula", viscosity_of(info))]
        else:
            references = [(f"eta {bv.PAPER_VISCOSITY}", bv.PAPER_VISCOSITY),
                          (f"eta {bv.ENGINE_VISCOSITY}", bv.ENGINE_VISCOSITY)]
            for eta in (bv.PAPER_VISCOSITY - bv.PAPER_VISCOSITY_ERROR, bv.PAPER_VISCOSITY + bv.PAPER_VISCOSITY_ERROR):
                print(f"  theory 2 D_R_perp (eta={eta}): {bv.rotational_decay_rate_theory(info['bz'], info['bx'], eta):.4e}")
        theories = [(label, bv.rotational_decay_rate_theory(info["bz"], info["bx"], eta)) for label, eta in references]
        for label, theory in theories:
            print(f"  theory 2 D_R_perp ({label}): {theory:.4e}")
        for max_lag_time in info["fit_lags"]:
            lag = int(round(max_lag_time / dt))
            try:
                k, ke, t, c = bv.fit_decay_rate(trace.axis, dt, lag, n_blocks=info.get("n_blocks", 8))
            except bv.ValidationInputError as err:  # a partial run: the trace is still too short
                print(f"  fit up to t={max_lag_time}: not yet ({err})")
                continue
            ratios = ", ".join(f"{k / theory:.3f} ± {ke / theory:.3f} ({label})" for label, theory in theories)
            print(f"  fit up to t={max_lag_time}: 2D_R = {k:.4e} ± {ke:.4e}  ratio to theory {ratios}   "
                  f"C(t_max)={c[-1]:.3f}")
        d_theory = 0.5 * bv.rotational_decay_rate_theory(info["bz"], info["bx"], viscosity_of(info))
        longest = float(trace.time[-1] - trace.time[0]) / 20  # the integral's noise grows like sqrt(t / T)
        lags = [t for t in (1, 2, 5, 10, 20, 50, 100, 200, 500, 1000, 2000) if t <= longest]
        if lags:
            running = bv.running_rotational_diffusion(trace.omega_body, dt, int(round(lags[-1] / dt)))
            print(f"  Green-Kubo D_perp(t) / D_R (eta {viscosity_of(info):.2f}): "
                  + "  ".join(f"t={t}: {running[int(round(t / dt))] / d_theory:.3f}" for t in lags))
    if kind in ("swim", "flow"):
        u, ue = bv.swim_speed_measured(trace, n_blocks=20)
        u0 = float(swim_speed(info["bz"], info["bx"], info["B1"]))
        print(f"  <e.U> = {u:.5f} ± {ue:.5f}   theory U0 = {u0:.5f}   ratio {u / u0:.3f} ± {ue / u0:.3f}")
    if kind == "flow":
        report_flow_field(bv.BodyFrameFlowField.load(OUT / f"{name}_flow.npz"), info)


def report_flow_field(field, info):
    B2 = info["B1"] * info["beta"]
    bz = info["bz"]
    print(f"  flow field: {field.samples} snapshots, {len(field.blocks)} blocks")
    for factor in (1, 2, 4):
        grid = field.coarsened(factor)
        for gap, window in ((0.5, (1.5 * bz, 1.5 * bz)), (0.5, (2.0 * bz, 2.0 * bz)), (1.0, (2.0 * bz, 2.0 * bz))):
            try:
                cmp = bv.flow_field_comparison(grid, bz, info["bx"], info["B1"], B2, gap=gap, window=window)
            except bv.ValidationInputError as err:  # a small body: no coarse bin outside it in the window
                print(f"  flow: bins {grid.spacing:g}, gap {gap:g}: {err}")
                continue
            print(f"  flow: bins {grid.spacing:g}, gap {cmp.gap:g}, window rho,|z| < {cmp.window}, {cmp.n_bins} bins:"
                  f" median dv = {cmp.median_error:.3f} (rho {cmp.median_error_rho:.3f}, z {cmp.median_error_z:.3f}),"
                  f" median stat.err/|v| = {cmp.median_statistical_error:.3f}, amplitude = {cmp.amplitude:.3f}"
                  f" ± {cmp.amplitude_error:.3f}, chi2/bin = {cmp.chi2_per_bin:.2f}")


def print_equipartition(eq):
    for label, r, e in (("<U^2> M/kT'", eq.velocity, eq.velocity_error),
                        ("<Ob^2> I/kT", eq.angular, eq.angular_error)):
        print(f"  {label}: " + "  ".join(f"{x:.4f}±{y:.4f}" for x, y in zip(r, e)))
    print("  largest deviation 1-ratio: %s %.4f ± %.4f" % eq.largest_deviation())
    print("  pooled: " + "  ".join(f"{k} {r:.4f}±{e:.4f}" for k, (r, e) in eq.pooled.items()))


def pooled_speed(speeds):
    """The inverse-variance mean of the (<e.U>, error) pairs of independent runs, and its error
    (the error of a mean velocity does not grow with the velocity: no bias from the weights)."""
    weights = np.array([1.0 / e**2 for _, e in speeds])
    return float(np.sum(weights * [u for u, _ in speeds]) / weights.sum()), float(1.0 / math.sqrt(weights.sum()))


def report_combined(names):
    """Runs of one body pooled over seeds: flow runs (swim speed and flow field, an ensemble
    average) or passive runs (equipartition, each run weighted by its analysed time)."""
    infos = [run_info(name) for name in names]
    passive = all(i["kind"] in ("equipartition", "orientation") for i in infos)
    keys = ("collision", "bz", "bx", "box") if passive else ("kind", "collision", "bz", "bx", "B1", "beta", "box")
    scenes = [tuple({"collision": "srd+a", **i}.get(k) for k in keys)
              for i in infos]  # runs from before --collision were srd+a
    if not (passive or all(i["kind"] == "flow" for i in infos)) or len(set(scenes)) != 1:
        raise SystemExit(f"--combine takes flow runs of one scene, or passive runs of one body; got {scenes}")
    info = infos[0]
    if passive:
        traces = [saved_trace(n, i) for n, i in zip(names, infos)]
        durations = [float(t.time[-1] - t.time[0]) for t in traces]
        print(f"== {' + '.join(names)}: equipartition over {sum(durations):.0f} time units "
              f"({', '.join(f'{d:.0f}' for d in durations)})")
        print_equipartition(bv.Equipartition.combined([bv.equipartition(t, n_blocks=20) for t in traces], durations))
        return
    print(f"== {' + '.join(names)}")
    u, ue = pooled_speed([bv.swim_speed_measured(saved_trace(n, i), n_blocks=20) for n, i in zip(names, infos)])
    u0 = float(swim_speed(info["bz"], info["bx"], info["B1"]))
    print(f"  <e.U> (weighted mean) = {u:.5f} ± {ue:.5f}   theory U0 = {u0:.5f}   ratio {u / u0:.3f} ± {ue / u0:.3f}")
    report_flow_field(bv.BodyFrameFlowField.combined([bv.BodyFrameFlowField.load(OUT / f"{n}_flow.npz")
                                                      for n in names]), info)


def viscosity_of(info):
    """The viscosity the theory takes for a run: the engine's measured SRD+a value, or plain
    SRD's formula (which this engine meets within 1.4 %, docs/records/validation_fluid.md)."""
    return srd_viscosity(10, 130, 0.02) if info.get("collision", "srd+a") == "srd" else bv.ENGINE_VISCOSITY


def figure4(names, fit_time, max_lag_time, stem="figure_4"):
    """The paper's Fig. 4 from saved orientation runs: results/validation_bodies/STEM.png."""
    from analysis import figures

    curves = []
    for name in names:
        info = run_info(name)
        trace = saved_trace(name, info)
        dt = float(trace.time[1] - trace.time[0])
        rate, error, _, _ = bv.fit_decay_rate(trace.axis, dt, int(round(fit_time / dt)),
                                              n_blocks=info.get("n_blocks", 8))
        lag = min(int(round(max_lag_time / dt)), len(trace.time) // 2)
        simulated = float(trace.time[-1])
        theory = bv.rotational_decay_rate_theory(info["bz"], info["bx"], viscosity_of(info))
        curves.append({"label": f"$b_z = {info['bz']:g}, b_x = {info['bx']:g}$, {info['box']}$^3$, "
                                f"{info.get('collision', 'srd+a')}, $T = {simulated:.0f}$",
                       "t": np.arange(lag + 1) * dt, "c": bv.orientation_correlation_measured(trace.axis, lag),
                       "rate": rate, "rate_error": error, "fit_time": fit_time, "theory": theory,
                       # the Green-Kubo integral's noise grows like sqrt(t / T): drawn to T / 20
                       "running": bv.running_rotational_diffusion(trace.omega_body, dt, lag) / (0.5 * theory),
                       "running_until": float(trace.time[-1] - trace.time[0]) / 20})
        print(f"{name}: 2D_R fit t <= {fit_time:g}: {rate:.4e} ± {error:.4e}, theory (eta "
              f"{viscosity_of(info):.2f}) {theory:.4e}, ratio {rate / theory:.3f} ± {error / theory:.3f}")
    paths = figures.save(figures.orientation_correlation(curves), OUT / stem)
    print("  wrote " + ", ".join(map(str, paths)))


def figure5(names, stem="figure_5"):
    """The paper's Fig. 5 from saved swim and flow runs: <e.U>/B1 against e, the seeds of one
    (bz, bx, B1, beta) pooled by inverse variance, beside Eq. 29: results/validation_bodies/STEM.png."""
    from analysis import figures

    groups = {}
    for name in names:
        info = run_info(name)
        if info["kind"] not in ("swim", "flow"):
            raise SystemExit(f"figure5 takes swim or flow runs; {name} is a {info['kind']} run")
        u, ue = bv.swim_speed_measured(saved_trace(name, info), n_blocks=20)
        groups.setdefault((info["bz"], info["bx"], info["B1"], info["beta"]), []).append((u, ue))
    points = []
    for (bz, bx, B1, beta), speeds in sorted(groups.items()):
        u, ue = pooled_speed(speeds)
        u0 = float(swim_speed(bz, bx, B1))
        points.append({"e": math.sqrt(1.0 - (bx / bz) ** 2), "u": u / B1, "error": ue / B1, "beta": float(beta),
                       "runs": len(speeds)})
        print(f"  bz={bz:g} bx={bx:g} B1={B1:g} beta={beta:g}: {len(speeds)} run(s), <e.U>/U0 = "
              f"{u / u0:.3f} ± {ue / u0:.3f}")
    e = np.linspace(0.0, 0.99, 200)
    theory = np.array([float(swim_speed(1.0, math.sqrt(1.0 - x * x), 1.0)) for x in e])
    paths = figures.save(figures.swim_speed_against_eccentricity(points, e, theory), OUT / stem)
    print("  wrote " + ", ".join(map(str, paths)))


def figure6(names, factor, extent, stem=None):
    """The paper's Fig. 6 from saved flow runs (one squirmer; several runs are combined):
    results/validation_bodies/STEM.png (default NAME_figure_6, the first run's name)."""
    from analysis import figures

    infos = [run_info(name) for name in names]
    field = bv.BodyFrameFlowField.combined([bv.BodyFrameFlowField.load(OUT / f"{n}_flow.npz") for n in names])
    field = field.coarsened(factor)
    bz, bx, B1, beta = (infos[0][k] for k in ("bz", "bx", "B1", "beta"))
    v_rho, v_z, _, _, _ = field.mean()
    t_rho, t_z = bv.theory_on_grid(field, bz, bx, B1, B1 * beta)
    inside = ~bv.bins_outside(field, bz, bx, gap=0.0)
    keep_r, keep_z = field.rho_edges[1:] <= extent * bz + 1e-9, np.abs(field.z) < extent * bz
    cut = np.ix_(keep_r, keep_z)
    rho_edges = field.rho_edges[:keep_r.sum() + 1]
    z_edges = field.z_edges[np.r_[np.flatnonzero(keep_z), np.flatnonzero(keep_z)[-1] + 1]]
    cmp = bv.flow_field_comparison(field, bz, bx, B1, B1 * beta)
    title = (f"$b_z = {bz:g}, b_x = {bx:g}, B_1 = {B1:g}, \\beta = {beta:g}$; {len(names)} run(s), "
             f"{field.samples} snapshots; median $\\Delta v$ = {cmp.median_error:.2f}, A = {cmp.amplitude:.2f} "
             f"± {cmp.amplitude_error:.2f}")
    figure = figures.body_frame_flow(rho_edges, z_edges, (t_rho[cut], t_z[cut]), (v_rho[cut], v_z[cut]),
                                     inside[cut], bz, bx, title)
    paths = figures.save(figure, OUT / (stem or f"{names[0]}_figure_6"))
    print("  wrote " + ", ".join(map(str, paths)))


ENGINE_VERSION = "unknown"  # taken when a run starts: others edit the tree meanwhile


def parse(argv=None):
    """The command line's arguments (a run's, a report's or a figure's)."""
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("kind", choices=["equipartition", "orientation", "swim", "flow", "report", "figure4",
                                      "figure5", "figure6"])
    p.add_argument("name", nargs="*", help="report, figure4, figure5, figure6: the saved runs' names")
    p.add_argument("--max-lag-time", type=float, default=2000.0, help="figure4: the longest lag drawn")
    p.add_argument("--stem", help="figure4, figure5, figure6: the file name, without extension "
                   "(default figure_4, figure_5, NAME_figure_6)")
    p.add_argument("--combine", action="store_true", help="report: pool the named runs of one scene (flow) or one passive body (equipartition)")
    p.add_argument("--bin", type=int, default=2, help="figure6: bins of this many grid spacings (0.5 cells)")
    p.add_argument("--extent", type=float, default=2.0, help="figure6: half-plane drawn up to this many bz")
    p.add_argument("--bz", type=float)
    p.add_argument("--bx", type=float, default=2.0)
    p.add_argument("--B1", type=float, default=0.05)
    p.add_argument("--beta", type=float, default=0.0)
    p.add_argument("--box", type=int, default=24)
    p.add_argument("--steps", type=int, default=10000)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--sample-every", type=int, default=1)
    p.add_argument("--fluid-every", type=int, default=10)
    p.add_argument("--discard", type=float, default=10.0, help="equilibration time dropped (MPC units)")
    p.add_argument("--fit-lags", type=float, nargs="+", default=[20.0, 50.0, 100.0])
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--out-dir", type=pathlib.Path, help="the folder of the saved runs and figures "
                   "(default: results/validation_bodies/ of this repository)")
    p.add_argument("--collision", choices=["srd+a", "srd"], default="srd+a",
                   help="the fluid's collision rule (srd: no angular-momentum conservation)")
    p.add_argument("--chunk-steps", type=int, help="the engine saves its state "
                   "this often (a checkpoint), and the same command continues an interrupted run")
    args = p.parse_intermixed_args(argv)
    if args.bz is None:
        args.bz = 2.0 * args.bx
    return args


def run_name(args):
    """The name a run's files take in results/validation_bodies/ (NAME.npz, NAME.json, ...)."""
    tag = f"{args.kind}_bz{args.bz:g}_bx{args.bx:g}_L{args.box}_s{args.seed}"
    if args.collision != "srd+a":
        tag += f"_{args.collision}"
    if args.kind in ("swim", "flow"):
        tag += f"_B{args.B1:g}_beta{args.beta:g}"
    return tag


def main(argv=None):
    global OUT
    args = parse(argv)
    if args.out_dir is not None:
        OUT = args.out_dir.resolve()  # absolute: the engine runs from the repository
    if args.kind == "report" and args.combine:
        report_combined(args.name)
        return
    if args.kind == "report":
        for name in args.name:
            report(name)
        return
    if args.kind == "figure4":
        figure4(args.name, args.fit_lags[0], args.max_lag_time, args.stem or "figure_4")
        return
    if args.kind == "figure5":
        figure5(args.name, args.stem or "figure_5")
        return
    if args.kind == "figure6":
        figure6(args.name, args.bin, args.extent, args.stem)
        return
    global ENGINE_VERSION
    ENGINE_VERSION = provenance.git_revision()  # the commit, "-dirty" if engine/ differs from it
    tag = run_name(args)
    checkpoint_every = args.chunk_steps or 0
    if args.kind == "equipartition":
        trace, wall, _ = run(args, tag, checkpoint_every=checkpoint_every)
        save(tag, trace, meta(args, wall))
    elif args.kind == "orientation":
        trace, wall, _ = run(args, tag, checkpoint_every=checkpoint_every)
        save(tag, trace, meta(args, wall, fit_lags=args.fit_lags))
    elif args.kind == "swim":
        trace, wall, _ = run(args, tag, args.B1, args.beta, checkpoint_every=checkpoint_every)
        save(tag, trace, meta(args, wall, B1=args.B1, beta=args.beta))
    else:
        extent = min(3.0 * args.bz, args.box / 2 - 0.5)  # minimum image: no further than L/2
        trace, wall, flow = run(args, tag, args.B1, args.beta, checkpoint_every=checkpoint_every, flow_extent=extent)
        save(tag, trace, meta(args, wall, B1=args.B1, beta=args.beta), flow)
    report(tag)


if __name__ == "__main__":
    main()
