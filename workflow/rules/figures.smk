# Figures (PNG for the report, PDF beside it). One rule per figure, so that each has its caption.

FIGURES = (
    "fig7_squirmer_types",
    "fig9_initial_angle",
    "phase_beta_aspect",
    "phase_beta_slit_width",
    "walls_vs_periodic",
    "spheres_vs_spheroids",
    "box_size",
    "capture_sensitivity",
)


def figure_outputs(name):
    return {
        "png": report(
            f"{FIGURE_DIR}/{name}.png",
            caption=f"../report/{name}.rst",
            category="Figures",
            labels={"figure": name},
        ),
        "pdf": f"{FIGURE_DIR}/{name}.pdf",
    }


for _figure in FIGURES:

    rule:
        name:
            f"figure_{_figure}"
        localrule: True
        input:
            timeseries=f"{AGGREGATE_DIR}/timeseries.nc",
            fixed_points=f"{AGGREGATE_DIR}/fixed_points.csv",
            **({"sensitivity": f"{AGGREGATE_DIR}/capture_sensitivity.csv"} if _figure == "capture_sensitivity" else {}),
        output:
            **figure_outputs(_figure),
        params:
            figure=_figure,
            base=config["base"],
            sweep=config["name"],
            criterion=config["fixed_points"],
        script:
            "../scripts/figures.py"


FIGURE_FILES = [f"{FIGURE_DIR}/{name}.{ext}" for name in FIGURES for ext in ("png", "pdf")]
