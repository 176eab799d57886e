# One engine run per grid point and seed, and its per-run observables.
#   results/runs/<aspect~../bx~../.../seed~N>/scene.yaml       the engine's input
#   results/runs/<...>/run.nc                                    the engine's output
#   results/runs/<...>/observables.nc                            cos theta, d_s, e.U on tU0/sigma


# Checkpoints go beside run.nc as run.ckpt.npz, which is not a declared output: Snakemake deletes
# declared outputs before a job starts, and a restarted job resumes from the checkpoint. The
# checkpoint interval is not a param, so changing it reruns nothing.
CHECKPOINT_OPTION = (
    f" --checkpoint-every {config['engine']['checkpoint_every']}" if config["engine"]["checkpoint_every"] else ""
)


def run_engine_runtime(wildcards, threads, attempt):
    """Minutes for a run on the threads it actually gets (a profile's set-threads included),
    from its steps and particles; doubled on each retry."""
    row = SWEEP.loc[wildcards.run]
    engine = config["engine"]
    efficiency = engine["parallel_efficiency"] if threads > 1 else 1.0
    cost = sweep.core_hours(row["steps"], row["particles"], engine["cost_ns_per_particle_step"], efficiency)
    return sweep.runtime_minutes(cost, threads, engine["runtime_safety_factor"]) * 2 ** (attempt - 1)


rule scene:
    output:
        run_file("{run}", "scene.yaml"),
    params:
        # the full scene text: a change of the template or of the initial state reruns the run
        scene=lambda wildcards: SWEEP.at[wildcards.run, "scene_yaml"],
    localrule: True
    shell:
        # a shell job, not a `run:` block: that would start a Python process that parses the
        # whole workflow again, for every one of hundreds of small files
        "printf '%s' {params.scene:q} > {output}"


rule run_engine:
    input:
        scene=run_file("{run}", "scene.yaml"),
    output:
        run_file("{run}", "run.nc"),
    log:
        run_file("{run}", "engine.log"),
    params:
        engine=ENGINE_FINGERPRINT,
    threads: config["engine"]["threads"]
    resources:
        mem_mb=lambda wildcards: int(SWEEP.at[wildcards.run, "mem_mb"]),
        runtime=run_engine_runtime,
    shell:
        "resume=''; "
        "if [ -n '{CHECKPOINT_OPTION}' ] && [ -e {RUN_DIR}/{wildcards.run}/run.ckpt.npz ]; then resume=' --resume'; fi; "
        "python -m engine run {input.scene} --out {output} --threads {threads}{CHECKPOINT_OPTION}$resume "
        "> {log} 2>&1"


rule observables:
    input:
        run_file("{run}", "run.nc"),
    output:
        run_file("{run}", "observables.nc"),
    params:
        run="{run}",
    resources:
        runtime=10,
    script:
        "../scripts/observables.py"
