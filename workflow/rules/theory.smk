# Flow fields of the analytic spheroidal squirmer (analysis.theory): the paper's Fig. 1
# (puller β = 3 in the lab and the body frame) and Fig. 3 (B1 = 1, B2 = 0 and B1 = 0, B2 = 1),
# for bz/bx = 2. Self-contained: it is included before common.smk.

THEORY_DIR = "results/theory"
THEORY_PANELS = ("fig1a_puller_lab", "fig1b_puller_body", "fig3a_source_mode_lab", "fig3b_dipole_mode_lab")
THEORY_FIGURES = [f"{THEORY_DIR}/{panel}.{ext}" for panel in THEORY_PANELS for ext in ("png", "pdf")]


rule theory_figures:
    input:
        # Snakemake reruns a job when its script changes, not when an imported module does.
        theory=[f"{workflow.basedir}/analysis/theory/{module}.py" for module in ("squirmer", "gegenbauer", "spheroid")],
    output:
        THEORY_FIGURES,
    params:
        panels=THEORY_PANELS,
        outdir=THEORY_DIR,
    script:
        "../scripts/theory_figures.py"
