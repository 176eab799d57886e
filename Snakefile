# Top-level workflow. Rules live in workflow/rules/*.smk; the default target is declared
# here because Snakemake ignores the default target of an included file.
#
#   snakemake                                    the default (reduced) sweep, config/config.yaml
#   snakemake --config seeds=1                   the same with one key changed
#   snakemake --configfile config/paper.yaml     the paper's study
#   snakemake speed_accuracy / stability         cost against error, where methods break
#   snakemake validation                         the single-body validations (Figs. 4-6; hours)
#   snakemake fluid_validation                   the fluid's viscosity, slip and temperature (an hour)
# See docs/pipeline.md.

# The default sweep. A --configfile replaces it instead of being merged into it: a merge would add
# the default's studies to the other sweep's. --config KEY=VALUE applies on top of either. The
# path is absolute so that --directory elsewhere finds it.
if not workflow.overwrite_configfiles:

    configfile: f"{workflow.basedir}/config/config.yaml"


include: "workflow/rules/theory.smk"
include: "workflow/rules/common.smk"
include: "workflow/rules/runs.smk"
include: "workflow/rules/aggregate.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/report.smk"
include: "workflow/rules/speed_accuracy.smk"
include: "workflow/rules/stability.smk"
include: "workflow/rules/validation.smk"
include: "workflow/rules/fluid_validation.smk"


rule all:
    default_target: True
    input:
        THEORY_FIGURES,
        PIPELINE_TARGETS,
