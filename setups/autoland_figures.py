"""Report figure of the sequential autoland run (setups/autoland.yaml): the parallel coordinates of thesis
Fig. 6.12, each step's result over the scaled criteria grouped by set-up (SCA, TECS, GS, FLARE, Monte Carlo),
as ``autoland_parallel.html`` and ``autoland_parallel.png``."""

from __future__ import annotations

from pathlib import Path

from mops.api import RunFolder, grouped_parallel_coordinates, grouped_parallel_png, register_figure

__all__ = ["GROUPS", "draw_parallel"]

NOMINAL_FLARE = ("flare.XTDnom", "flare.VZTDnom", "flare.THgrad", "flare.dHgrad", "flare.DEdot")
"""The flare's criteria on the nominal landing; its others are on the Monte Carlo landings."""
GROUPS = {"SCA": ["sca.*", "pitch.*"], "TECS": ["tecs.*"], "GS": ["glideslope.*"], "FLARE": list(NOMINAL_FLARE),
          "MONTE CARLO": ["flare.*"]}
"""Axis groups in the order of thesis Fig. 6.12; the glide slope's criteria are all on the Monte Carlo
landings (its capture criteria need a start off the beam: setups/glideslope.yaml), so GS stands for them."""


@register_figure("autoland_parallel")
def draw_parallel(run_dir: Path, out_dir: Path) -> list[Path]:
    """Write ``autoland_parallel.html`` (plotly, loads ``plotly.min.js`` beside it) and ``autoland_parallel.png``."""
    folder = RunFolder(run_dir)
    html = Path(out_dir) / "autoland_parallel.html"
    grouped_parallel_coordinates(folder, GROUPS).write_html(html, include_plotlyjs="directory")
    return [html, grouped_parallel_png(folder, GROUPS, Path(out_dir) / "autoland_parallel.png")]
