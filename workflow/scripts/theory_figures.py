"""Flow fields of the analytic spheroidal squirmer, as in Figs. 1 and 3 of the paper.

log10 |v| as a colour map and streamlines in the x–z plane (y = 0) around a bz = 2,
bx = 1 squirmer swimming along +z. Run by the Snakemake rule `theory_figures`, or alone:

    python workflow/scripts/theory_figures.py [OUTDIR]
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Ellipse  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
if "snakemake" in globals():  # Snakemake runs a copy of this file: find the checkout from the original
    REPO = Path(snakemake.scriptdir).resolve().parents[1]  # noqa: F821
sys.path.insert(0, str(REPO))

from analysis.theory import flow_field, swim_speed  # noqa: E402

BZ, BX = 2.0, 1.0  # bz/bx = 2 like the paper, lengths in units of bx
HALF_WIDTH = 5.0
PANELS = {
    "fig1a_puller_lab": dict(B1=1.0, B2=3.0, frame="lab", title="Fig. 1a: puller β = 3, laboratory frame"),
    "fig1b_puller_body": dict(B1=1.0, B2=3.0, frame="body", title="Fig. 1b: puller β = 3, body frame"),
    "fig3a_source_mode_lab": dict(B1=1.0, B2=0.0, frame="lab", title="Fig. 3a: B1 = 1, B2 = 0, laboratory frame"),
    "fig3b_dipole_mode_lab": dict(B1=0.0, B2=1.0, frame="lab", title="Fig. 3b: B1 = 0, B2 = 1, laboratory frame"),
}


def velocity_on_plane(B1, B2, frame, n=401):
    """(x, z, v_x, v_z) on a regular n × n grid of the x–z plane; NaN inside the body."""
    x = np.linspace(-HALF_WIDTH, HALF_WIDTH, n)
    z = np.linspace(-HALF_WIDTH, HALF_WIDTH, n)
    X, Z = np.meshgrid(x, z)  # rows: z, columns: x (matplotlib's convention)
    points = np.stack([X, np.zeros_like(X), Z], axis=-1)
    v = flow_field(points, BZ, BX, B1, B2, frame=frame)
    return x, z, v[..., 0], v[..., 2]


def draw_panel(ax, B1, B2, frame, title):
    x, z, vx, vz = velocity_on_plane(B1, B2, frame)
    speed = np.hypot(vx, vz)
    log_speed = np.ma.log10(np.ma.masked_where(~(speed > 0), speed))  # NaN inside the body
    levels = log_speed.compressed()
    mesh = ax.pcolormesh(x, z, log_speed, shading="auto", cmap="viridis", rasterized=True,
                         vmin=np.percentile(levels, 1), vmax=np.percentile(levels, 99.5))
    outside = np.isfinite(speed)
    ax.streamplot(x, z, np.where(outside, vx, 0.0), np.where(outside, vz, 0.0), color="white",
                  linewidth=0.6, density=1.4, arrowsize=0.7)
    ax.add_patch(Ellipse((0, 0), 2 * BX, 2 * BZ, facecolor="0.75", edgecolor="black", linewidth=0.8, zorder=3))
    ax.annotate("", xy=(0, 0.8 * BZ), xytext=(0, -0.8 * BZ), zorder=4,
                arrowprops=dict(arrowstyle="-|>", color="black", linewidth=1.0))  # swimming direction
    ax.set_xlim(-HALF_WIDTH, HALF_WIDTH)
    ax.set_ylim(-HALF_WIDTH, HALF_WIDTH)
    ax.set_aspect("equal")
    ax.set_xlabel("x / bx")
    ax.set_ylabel("z / bx")
    ax.set_title(title)
    bar = ax.figure.colorbar(mesh, ax=ax, shrink=0.85)
    unit = "B1" if B1 != 0 else "B2"
    bar.set_label(f"log10 (|v| / {unit})")
    if frame == "body":
        ax.text(0.02, 0.02, f"far field −U0 e_z, U0 = {swim_speed(BZ, BX, B1):.3f} B1", transform=ax.transAxes,
                color="white", fontsize=7)


def make_figures(outdir, panels=tuple(PANELS)):
    style = REPO / "analysis" / "style.mplstyle"
    if style.exists():
        plt.style.use(str(style))
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    for name in panels:
        fig, ax = plt.subplots(figsize=(4.6, 4.0))
        draw_panel(ax, **PANELS[name])
        for ext in ("png", "pdf"):
            fig.savefig(outdir / f"{name}.{ext}")
        plt.close(fig)


if __name__ == "__main__":
    if "snakemake" in globals():
        make_figures(snakemake.params.outdir, snakemake.params.panels)  # noqa: F821
    else:
        make_figures(sys.argv[1] if len(sys.argv) > 1 else REPO / "results" / "theory")
