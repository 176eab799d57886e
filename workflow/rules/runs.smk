# One engine run per grid point and seed, and its per-run observables.
#   results/runs/<aspect~../bx~../.../seed~N>/scene.yaml       the engine's input
#   results/runs/<...>/run.nc                                    the engine's output
#   results/runs/<...>/run.cost.json                             what it cost (engine run --cost)
#   results/runs/<...>/observables.nc                            cos theta, d_s, e.U on tU0/sigma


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
        run=run_file("{run}", "run.nc"),
        cost=run_file("{run}", "run.cost.json"),
    log:
        run_file("{run}", "engine.log"),
    params:
        engine=ENGINE_FINGERPRINT,
        device=ENGINE_DEVICE,
    threads: config["engine"]["threads"]
    resources:
        mem_mb=lambda wildcards: int(SWEEP.at[wildcards.run, "mem_mb"]),
        runtime=run_engine_runtime,
        gpu=1 if ENGINE_DEVICE == "gpu" else 0,
    shell:
        # Snakemake deletes a job's log before every attempt, so each attempt's log is also
        # hard-linked as engine.log.N (N = 1, 2, ...), which Snakemake leaves alone: the logs of
        # failed, killed and resumed attempts stay. `exec`: the engine replaces the shell, so a
        # signal to the job (Ctrl-C, scancel, a time limit) reaches the engine itself.
        "resume=''; "
        "if [ -n '{CHECKPOINT_OPTION}' ] && [ -e {RUN_DIR}/{wildcards.run}/run.ckpt.npz ]; then resume=' --resume'; fi; "
        "n=1; while [ -e {log}.$n ]; do n=$((n + 1)); done; "
        ": > {log}; ln -f {log} {log}.$n; "
        "echo \"== attempt $n: $(date -u +%Y-%m-%dT%H:%M:%SZ) on $(uname -n), pid $$${{resume:+, resumed from the checkpoint}}\" >> {log}; "
        "exec {ENGINE_PYTHON:q} -m engine run {input.scene} --out {output.run} --cost {output.cost} --threads {threads} --device {params.device}{CHECKPOINT_OPTION}$resume "
        ">> {log} 2>&1"


rule observables:
    input:
        run_file("{run}", "run.nc"),
    output:
        run_file("{run}", "observables.nc"),
    params:
        # names the run in messages; its grid point and seed index are the run file's labels
        run="{run}",
    resources:
        runtime=10,
    script:
        "../scripts/observables.py"
