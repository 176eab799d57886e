# Top-level workflow. Rules live in workflow/rules/*.smk; the default target is declared
# here because Snakemake ignores the default target of an included file.

include: "workflow/rules/theory.smk"


rule all:
    default_target: True
    input:
        THEORY_FIGURES,
