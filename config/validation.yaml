# The single-body validations of docs/records/validation_bodies.md (the paper's Sec. V, Figs. 4-6).
# Each run is `python studies/validate_bodies.py ARGS`: python -m engine run of a scene file,
# checkpointed where --chunk-steps says (an interrupted run continues from its checkpoint), its
# trace saved as results/validation_bodies/NAME.npz + NAME.json (flow runs: NAME_flow.npz too),
# NAME given by the arguments (validate_bodies.run_name). Each figure draws saved runs.
#   python -m snakemake --cores 2 validation              every run and figure (about 17 core-hours:
#                                                         10 h of them the bz = 9 body's 10^6 steps)
#   python -m snakemake --cores 2 results/validation_bodies/figure_5.png    one figure and its runs
#   python -m snakemake --cores 1 validation_reference    copy the figures into results/reference/validation/
# Another file: --config validation_config=FILE (workflow/schemas/validation.schema.yaml).
runs:
  # Fig. 4: the paper's bodies, about one decorrelation time each (section 2 of the record)
  - orientation --bz 6 --bx 3 --box 26 --steps 1000000 --sample-every 10 --chunk-steps 20000 --discard 20 --fit-lags 20 50 100 200 500
  - orientation --bz 9 --bx 3 --box 37 --steps 1000000 --sample-every 10 --chunk-steps 20000 --discard 20 --fit-lags 20 50 100 200 500
  # the R = 3 sphere with and without angular-momentum conservation (docs/records/stability.md)
  - orientation --bz 3 --bx 3 --box 14 --steps 200000 --sample-every 5 --chunk-steps 20000 --discard 2 --fit-lags 5 10 20 50 100
  - orientation --bz 3 --bx 3 --box 14 --steps 200000 --sample-every 5 --chunk-steps 20000 --discard 2 --fit-lags 5 10 20 50 100 --collision srd
  # Fig. 5: B1 = 0.05 swimmers from the sphere to bz/bx = 3 (section 3)
  - swim --bz 3 --bx 3 --B1 0.05 --beta 0 --box 18 --steps 20000 --discard 20 --seed 1
  - swim --bz 3 --bx 3 --B1 0.05 --beta 0 --box 18 --steps 20000 --discard 20 --seed 2
  - swim --bz 3 --bx 3 --B1 0.05 --beta 3 --box 18 --steps 20000 --discard 20 --seed 1
  - swim --bz 3 --bx 3 --B1 0.05 --beta 3 --box 18 --steps 20000 --discard 20 --seed 2
  - swim --bz 3 --bx 3 --B1 0.05 --beta -3 --box 18 --steps 20000 --discard 20 --seed 1
  - swim --bz 3 --bx 3 --B1 0.05 --beta -3 --box 18 --steps 20000 --discard 20 --seed 2
  - swim --bz 4.5 --bx 3 --B1 0.05 --beta 0 --box 24 --steps 16000 --discard 20 --seed 1
  - swim --bz 9 --bx 3 --B1 0.05 --beta 0 --box 38 --steps 16000 --discard 20 --seed 1
  - swim --bz 9 --bx 3 --B1 0.05 --beta 0 --box 38 --steps 16000 --discard 20 --seed 2
  - swim --bz 9 --bx 3 --B1 0.05 --beta 0 --box 38 --steps 16000 --discard 20 --seed 3
  # Figs. 5 and 6: the flow field of the neutral (bz, bx) = (6, 3) squirmer and of a puller (section 4)
  - flow --bz 6 --bx 3 --B1 0.05 --beta 0 --box 30 --steps 10000 --fluid-every 10 --discard 20 --seed 1
  - flow --bz 6 --bx 3 --B1 0.05 --beta 0 --box 30 --steps 8000 --fluid-every 2 --discard 20 --seed 2
  - flow --bz 6 --bx 3 --B1 0.01 --beta 3 --box 30 --steps 20000 --fluid-every 2 --discard 20 --seed 1
  - flow --bz 6 --bx 3 --B1 0.01 --beta 3 --box 30 --steps 20000 --fluid-every 2 --discard 20 --seed 2
  - flow --bz 6 --bx 3 --B1 0.01 --beta 3 --box 30 --steps 20000 --fluid-every 2 --discard 20 --seed 3
  - flow --bz 6 --bx 3 --B1 0.01 --beta 3 --box 30 --steps 20000 --fluid-every 2 --discard 20 --seed 4
figures:
  # stem: {draw: figure4 | figure5 | figure6, runs: [NAME, ...], args: more arguments of that draw}
  figure_4:
    draw: figure4
    runs: [orientation_bz6_bx3_L26_s1, orientation_bz9_bx3_L37_s1]
    args: --fit-lags 50 --max-lag-time 10000
  figure_4_sphere_srd_vs_srda:
    draw: figure4
    runs: [orientation_bz3_bx3_L14_s1, orientation_bz3_bx3_L14_s1_srd]
    args: --fit-lags 50 --max-lag-time 1000
  figure_5:
    draw: figure5
    runs: [swim_bz3_bx3_L18_s1_B0.05_beta0, swim_bz3_bx3_L18_s2_B0.05_beta0, swim_bz3_bx3_L18_s1_B0.05_beta3,
           swim_bz3_bx3_L18_s2_B0.05_beta3, swim_bz3_bx3_L18_s1_B0.05_beta-3, swim_bz3_bx3_L18_s2_B0.05_beta-3,
           swim_bz4.5_bx3_L24_s1_B0.05_beta0, swim_bz9_bx3_L38_s1_B0.05_beta0, swim_bz9_bx3_L38_s2_B0.05_beta0,
           swim_bz9_bx3_L38_s3_B0.05_beta0, flow_bz6_bx3_L30_s1_B0.05_beta0, flow_bz6_bx3_L30_s2_B0.05_beta0]
  flow_bz6_bx3_L30_s1_B0.05_beta0_figure_6:
    draw: figure6
    runs: [flow_bz6_bx3_L30_s1_B0.05_beta0, flow_bz6_bx3_L30_s2_B0.05_beta0]
    args: --bin 2
  flow_bz6_bx3_L30_s1_B0.01_beta3_figure_6:
    draw: figure6
    runs: [flow_bz6_bx3_L30_s1_B0.01_beta3, flow_bz6_bx3_L30_s2_B0.01_beta3, flow_bz6_bx3_L30_s3_B0.01_beta3,
           flow_bz6_bx3_L30_s4_B0.01_beta3]
    args: --bin 2
