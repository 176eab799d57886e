# One engine run per grid point and seed, and its per-run observables.
#   results/runs/<aspect~../bx~../.../seed~N>/scene.yaml       the engine's input
#   results/runs/<...>/run.nc                                    the engine's output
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
