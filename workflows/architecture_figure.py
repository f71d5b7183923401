"""Regenerate docs/figures/architecture.png: the data flow of a sweep across the layers.

Boxes are the stages (config -> plan -> batch payloads -> dispatch -> worker -> batch result ->
store -> limits -> statistics/fits -> report) with the object each stage hands on and the
module and function that make it; the bands are the layers (workflows, conf, sweep, models).
Matplotlib only (Agg backend); docs/architecture.md explains the figure::

    python workflows/architecture_figure.py
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import FancyArrowPatch, FancyBboxPatch, Rectangle  # noqa: E402

OUT = Path(__file__).resolve().parents[1] / "docs" / "figures" / "architecture.png"

W, H = 15.0, 8.0  # figure size [in]; the axes use inches as data units
BOX_W, BOX_H = 2.25, 1.3
XS = (3.3, 5.8, 8.3, 10.8, 13.3)  # box centres of the two sweep rows [in]
Y_RUN, Y_ANA = 3.05, 5.15  # lower row (run), upper row (analysis) [in]

BANDS = (  # (x0, y0, width, height, colour, label)
    (0.0, 6.95, W, 1.05, "#eeeeee", "workflows/  (end-to-end recipes; import sweep)"),
    (0.0, 1.55, 2.0, 5.3, "#fff4d6", "conf/"),
    (2.05, 1.55, W - 2.05, 5.3, "#e4eef8", "src/sweep  (orchestration)"),
    (0.0, 0.0, W, 1.45, "#e5f3e0", "src/models  (physics)"),
)

# (centre x, centre y, title, object handed on, module lines)
STAGES = (
    (XS[0], Y_RUN, "config", "RailsweepConfig",
     ["sweep.config", "compose()"]),
    (XS[1], Y_RUN, "plan", "Plan · StudyPlan · StudyContext",
     ["sweep.engine.run.build()", "sweep.studies.grid.plan()", "Study.plan()"]),
    (XS[2], Y_RUN, "batch payloads", "BatchPayload (one chunk)",
     ["sweep.engine.worker", "make_payloads()", "StudyStore.missing_blocks()"]),
    (XS[3], Y_RUN, "dispatch", "Backend",
     ["sweep.backends", "open_backend()", "Backend.map_batches()"]),
    (XS[4], Y_RUN, "worker", "one block, line by line",
     ["sweep.engine.worker.run_batch()", "sweep.engine.search.walk_line()",
      "Study.case_inputs()"]),
    (XS[4], Y_ANA, "batch result", "BatchResult",
     ["sweep.plan.BatchResult", "(to on_done in the driver)"]),
    (XS[3], Y_ANA, "store", "<study>.zarr (Zarr v3)",
     ["sweep.engine.store", "open_store()", "StudyStore.write()"]),
    (XS[2], Y_ANA, "limits", "<study>-limits.zarr",
     ["sweep.analysis.limits", "open_study() · study_limits()", "write_limits()"]),
    (XS[1], Y_ANA, "statistics / fits", "xarray Datasets",
     ["sweep.analysis.stats", "sweep.analysis.fit", "limit_table() · fit_eq2() ..."]),
    (XS[0], Y_ANA, "report", "report.md/.html/.json, figures/",
     ["sweep.report.build", "analyze()", "sweep.report.figures"]),
)

MODELS = (  # (centre x, title, lines)
    (4.0, "parameter dataclasses (the config schemas)",
     "models.params.Validated · VehicleParams · StructureParams\n"
     "models.wheel_rail.WheelRailParams · models.parameter_sets"),
    (11.9, "one run: models.simulate.simulate() -> Result",
     "the whole time loop in one Numba kernel (models._jit)\n"
     "vehicle · contact · structure · track · excitation"),
)


def _box(ax, x, y, w, h, face, edge="#333333", lw=1.0):
    ax.add_patch(FancyBboxPatch((x - w / 2, y - h / 2), w, h, boxstyle="round,pad=0.02,rounding_size=0.08",
                                fc=face, ec=edge, lw=lw, zorder=2))


def _arrow(ax, p, q, style="-|>", dashed=False, colour="#333333"):
    ax.add_patch(FancyArrowPatch(p, q, arrowstyle=style, mutation_scale=14, lw=1.3, color=colour,
                                 linestyle=(0, (4, 3)) if dashed else "-", zorder=3,
                                 shrinkA=0, shrinkB=0))


def draw() -> plt.Figure:
    """The architecture figure."""
    fig = plt.figure(figsize=(W, H))
    ax = fig.add_axes([0, 0, 1, 1])
    ax.set_xlim(0, W)
    ax.set_ylim(0, H)
    ax.axis("off")
    for x0, y0, w, h, colour, label in BANDS:
        ax.add_patch(Rectangle((x0, y0), w, h, fc=colour, ec="none", zorder=0))
        ax.text(x0 + 0.12, y0 + h - 0.12, label, ha="left", va="top", fontsize=10.5,
                fontweight="bold", color="#444444", zorder=1)

    # workflows band: the entry points
    ax.text(W / 2, 7.32,
            "workflows/*.py and the railsweep commands (sweep.cli, one module per command) drive the "
            "flow below:\nrailsweep plan = build() · railsweep run = build() + run() (+ analyze() "
            "when every case is done) · railsweep analyze = analyze()",
            ha="center", va="center", fontsize=9.5, zorder=2)

    # conf band
    _box(ax, 1.0, Y_RUN, 1.7, 2.3, "white")
    ax.text(1.0, Y_RUN + 0.85, "config groups", ha="center", va="center", fontsize=10,
            fontweight="bold", zorder=4)
    ax.text(1.0, Y_RUN - 0.15, "config.yaml\nstructure/  wave/\nvehicle/  contact/\ntrack/  cluster/\n"
            "study/  preset/", ha="center", va="center", fontsize=8, family="monospace",
            linespacing=1.35, zorder=4)
    ax.text(1.0, 5.15, "+ key=value\noverrides\n(Hydra)", ha="center", va="center", fontsize=8.5,
            style="italic", zorder=4)
    _arrow(ax, (1.85, Y_RUN), (XS[0] - BOX_W / 2, Y_RUN))

    # sweep stages
    for x, y, title, obj, mods in STAGES:
        _box(ax, x, y, BOX_W, BOX_H, "white")
        top = y + BOX_H / 2
        ax.text(x, top - 0.2, title, ha="center", va="center", fontsize=10.5, fontweight="bold",
                zorder=4)
        ax.text(x, top - 0.44, obj, ha="center", va="center", fontsize=8, style="italic",
                color="#1f4e79", zorder=4)
        ax.text(x, top - 0.62, "\n".join(mods), ha="center", va="top", fontsize=7.3,
                family="monospace", linespacing=1.3, zorder=4)
    half = BOX_W / 2
    for i in range(4):  # run row, left to right
        _arrow(ax, (XS[i] + half, Y_RUN), (XS[i + 1] - half, Y_RUN))
    _arrow(ax, (XS[4], Y_RUN + BOX_H / 2), (XS[4], Y_ANA - BOX_H / 2))  # worker -> result
    for i in range(4, 0, -1):  # analysis row, right to left
        _arrow(ax, (XS[i] - half, Y_ANA), (XS[i - 1] + half, Y_ANA))
    ax.text((XS[3] + XS[4]) / 2 + 0.05, (Y_RUN + Y_ANA) / 2, "on_done(i, result)\n-> StudyStore.write",
            ha="left", va="center", fontsize=7.5, family="monospace", color="#555555", zorder=4)
    ax.text(XS[2], (Y_RUN + Y_ANA) / 2,
            "resume: open_store() reopens a store of the same config hash;\n"
            "only blocks with missing cases become payloads",
            ha="center", va="center", fontsize=7.8, style="italic", color="#555555", zorder=4)
    ax.text(2.2, 6.3,
            "layers (import-linter contract): cli > engine > report > studies | backends > line > "
            "analysis > config | waves | provenance > plan | schema",
            ha="left", va="center", fontsize=8.5, family="monospace", color="#333333", zorder=4)

    # models band
    for x, title, lines in MODELS:
        _box(ax, x, 0.65, 5.0, 0.95, "white")
        ax.text(x, 0.94, title, ha="center", va="center", fontsize=9, fontweight="bold", zorder=4)
        ax.text(x, 0.53, lines, ha="center", va="center", fontsize=7.5, family="monospace",
                linespacing=1.3, zorder=4)
    ax.text((6.5 + 9.4) / 2, 0.65, "imports only numpy,\nnumba, scipy and\nthe standard library",
            ha="center", va="center", fontsize=8.5, style="italic", color="#333333", zorder=4)
    _arrow(ax, (XS[0], Y_RUN - BOX_H / 2), (XS[0], 1.13), style="<|-|>", dashed=True)
    ax.text(XS[0] + 0.08, 1.95, "schemas: validated\nfrozen dataclasses", ha="left", va="center",
            fontsize=7.5, style="italic", color="#555555", zorder=4)
    _arrow(ax, (XS[4], Y_RUN - BOX_H / 2), (XS[4], 1.13), dashed=True)
    ax.text(XS[4] + 0.08, 1.95, "one call per case", ha="left", va="center", fontsize=7.5,
            style="italic", color="#555555", zorder=4)
    return fig


def main() -> Path:
    """Draw and write the PNG."""
    fig = draw()
    OUT.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(OUT, dpi=100)
    plt.close(fig)
    return OUT


if __name__ == "__main__":
    print(main())
