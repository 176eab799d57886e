# SLURM profile (snakemake-executor-plugin-slurm), for the paper's study:
#   snakemake --configfile config/paper.yaml --workflow-profile workflow/profiles/slurm
# Per-rule resources: run_engine gets the threads set here (default: the config's
# engine.threads); its mem_mb and runtime (minutes) are estimated per run in the Snakefile from
# the box size, the number of steps and the threads it gets (analysis/sweep.py: memory_mb,
# runtime_minutes, with engine.cost_ns_per_particle_step), the runtime doubled on a retry.
# Site-specific keys (partition, account) go into default-resources below or on the command
# line (--default-resources slurm_account=...).
# On GPUs: `device: gpu` under `engine:` in the sweep's config makes each run job ask for one
# GPU (resources gpu=1, the plugin's GPU request); name the GPU partition with
# --set-resources run_engine:slurm_partition=gpu.
executor: slurm
jobs: 100
latency-wait: 60
retries: 1
rerun-incomplete: true
printshellcmds: true
show-failed-logs: true
default-resources:
  mem_mb: 2000
  runtime: 30
  # slurm_partition: "compute"
  # slurm_account: "my_account"
set-threads:
  run_engine: 8
  observables: 1
# Each run's observables go with the run into one cluster job; the aggregation, the figures and
# the summary are local rules (cheap; no queueing) on the submitting node.
groups:
  - run_engine=pair_run
  - observables=pair_run
local-cores: 2
