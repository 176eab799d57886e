# The MPC fluid against theory beyond the fast tests: the numbers of docs/records/validation_fluid.md.
#   python -m snakemake --cores 2 fluid_validation        every study below (about 1 core-hour)
#   python -m snakemake --cores 1 results/viscosity/kolmogorov_srda_ly16.txt    one case
# Not part of `rule all`. Each job runs one study script of studies/ (each of its runs a scene file
# through python -m engine run, the run files in results/viscosity/) and keeps what it prints, the
# figures the record quotes, as results/viscosity/<study>[_<case>].txt:
#   kolmogorov_<case>     viscosity from Kolmogorov flow (periodic box), SRD and SRD+a, Ly = 16 and 32
#   poiseuille_<case>     Poiseuille runs beyond the tests: the wall slip against width and mean free path
#   kinetic_temperature   the particles' kinetic temperature against the thermostat's cell estimator
#   wall_slip_model       the mean-field model of the slit wall's slip (no engine; seconds)
# The slow pytest validations (tests/test_viscosity.py, tests/test_kolmogorov.py -m slow) are the rest.

import sys

from studies import viscosity_extra as fluid_poiseuille_study
from studies import viscosity_kolmogorov as fluid_kolmogorov_study

FLUID_DIR = "results/viscosity"  # outputs (ignored by git)
FLUID_PYTHON = sys.executable
FLUID_STUDIES = str(REPO / "studies")
FLUID_OUTPUTS = ([f"{FLUID_DIR}/kolmogorov_{case}.txt" for case in fluid_kolmogorov_study.CASES]
                 + [f"{FLUID_DIR}/poiseuille_{case}.txt" for case in fluid_poiseuille_study.CASES]
                 + [f"{FLUID_DIR}/kinetic_temperature.txt", f"{FLUID_DIR}/wall_slip_model.txt"])


rule fluid_validation:
    input:
        FLUID_OUTPUTS,


rule fluid_kolmogorov:
    output:
        f"{FLUID_DIR}/kolmogorov_{{case}}.txt",
    log:
        f"{FLUID_DIR}/kolmogorov_{{case}}.log",
    wildcard_constraints:
        case="|".join(fluid_kolmogorov_study.CASES),
    threads: 1
    shell:
        "NUMBA_NUM_THREADS=1 {FLUID_PYTHON} {FLUID_STUDIES}/viscosity_kolmogorov.py {wildcards.case} "
        "--out {FLUID_DIR} > {output} 2> {log}"


rule fluid_poiseuille:
    output:
        f"{FLUID_DIR}/poiseuille_{{case}}.txt",
    log:
        f"{FLUID_DIR}/poiseuille_{{case}}.log",
    wildcard_constraints:
        case="|".join(fluid_poiseuille_study.CASES),
    threads: 1
    shell:
        "NUMBA_NUM_THREADS=1 {FLUID_PYTHON} {FLUID_STUDIES}/viscosity_extra.py {wildcards.case} "
        "--out {FLUID_DIR} > {output} 2> {log}"


rule fluid_kinetic_temperature:
    output:
        f"{FLUID_DIR}/kinetic_temperature.txt",
    log:
        f"{FLUID_DIR}/kinetic_temperature.log",
    threads: 1
    shell:
        "NUMBA_NUM_THREADS=1 {FLUID_PYTHON} {FLUID_STUDIES}/viscosity_kinetic_temperature.py "
        "--out {FLUID_DIR}/kinetic_temperature > {output} 2> {log}"


rule fluid_wall_slip_model:
    output:
        f"{FLUID_DIR}/wall_slip_model.txt",
    threads: 1
    shell:
        "{FLUID_PYTHON} {FLUID_STUDIES}/viscosity_wall_slip_model.py 6 10 20 > {output}"
