"""`drake-polish tif`: the tool's footprint (its influence function) measured in simulation."""

from drake_polish.cli.parser import examples
from drake_polish.errors import EXIT_COMPLETED, EXIT_STOPPED

NAME = "tif"
HELP = "the tool's footprint measured in simulation: profile, removal rate, spacing"
DESCRIPTION = ("Run a straight stroke (and, for a rotary or orbital pad, a spot) at the "
               "scenario's force, law, part and tool motion, and write the footprint: its map, "
               "its profile across the stroke, the removal rate, and the spacing of parallel "
               "passes that sums it flattest, with that ripple (tif.json, tif.npz, "
               "plots/tif.png; docs/removal.md).")
EXAMPLES = examples("drake-polish tif raster_flat --out results/tif_flat",
                    "drake-polish tif raster_cylinder --length 0.08 --out results/tif_cyl")
EXCLUSIVE = ()
REQUIRES = ()


def add_arguments(parser):
    parser.add_argument("scenario", metavar="SCENARIO",
                        help="a polishing scenario file or the name of a shipped one")
    parser.add_argument("--out", metavar="DIR",
                        help="the footprint's folder (default: results/<scenario>_tif)")
    parser.add_argument("--length", type=float, default=0.12, metavar="M",
                        help="the stroke's length along the part's x (default 0.12 m)")
    parser.add_argument("--dwell", type=float, default=10.0, metavar="S",
                        help="the spot's time pressed in place, for a rotary or orbital pad "
                             "(default 10 s)")
    parser.add_argument("--force", action="store_true",
                        help="replace an earlier footprint's folder (never anything else)")


def main(args) -> int:
    from drake_polish.config_io import data_kind, read_scenario_data, resolve_shipped
    from drake_polish.errors import UsageError
    from drake_polish.runs.tif import TifOptions, run_tif, tif_target
    path = resolve_shipped(args.scenario, "scenario")
    data = read_scenario_data(path)
    if data_kind(data, str(path)) != "polishing":
        raise UsageError("a footprint is a polishing scenario's", file=path, key="kind")
    out = tif_target(args.out, path.stem)
    summary = run_tif(data, str(path), out, TifOptions(length=args.length, dwell=args.dwell,
                                                       force=args.force))
    if "spacing_mm" not in summary:
        print(f"{path.stem}: no footprint: {summary.get('reason', '')} -> {out}")
        return EXIT_STOPPED
    print(f"{path.stem}: a pass removes {summary['pass_volume_mm3_per_m']:.3g} mm³ per m "
          f"({summary['removal_rate_mm3_per_min']:.3g} mm³/min in contact) over "
          f"{summary['footprint_width_mm']:.1f} mm; passes {summary['spacing_mm']:.1f} mm "
          f"apart sum flattest ({summary['ripple_pct']:.1f} % ripple, "
          f"{summary['mean_depth_per_pass_um']:.3g} µm per raster) -> {out}/tif.json")
    from drake_polish.scenario import scenario_from_data
    from drake_polish.scenario.footprint import kept_footprint
    if kept_footprint(scenario_from_data(data, str(path)).scenario) is not None:
        print(f"{path.stem}: kept for a raster's `spacing: auto` at this force, law, part and "
              f"tool motion")
    return EXIT_COMPLETED
