"""A scenario with a dwell plan (process.plan) in closed loop: plan, simulate, measure,
correct, for process.plan.iterations iterations, every one kept.

    DIR/iter_0 .. iter_N-1/  each iteration's own run folder (as `drake-polish run` writes)
    DIR/metrics.json         the iterations' figures and the chosen one's removal against
                             the target (metrics.json's `removal`, `plan`, `iterations`)
    DIR/plan.md              the iterations in a table
    DIR/dwell.npz            every iteration's profile (knots, force, feed), its predicted
                             map, the map simulated and the correction it was planned with
    DIR/plots/dwell_force.png  the press along the path, planned and achieved
    DIR/plots/dwell_maps.png   target, predicted, simulated and residual maps

The correction is the model's error: iteration k + 1 plans for the target less
c_{k+1} = gain · (simulated_k − predicted_k) over the region (its mean taken off for a map,
whose uniform layer the plan chooses freely), so that what the simulation removes beside
the model (a press followed with a lag, a pressure field that is not the model's uniform
one) is aimed off. It is not summed over the iterations: a residual the press along the
path cannot change (a line along a pass) would grow in a sum from one iteration to the
next and drive the plan to its bounds; the model's error stays its own size. The chosen
iteration is the one with the least residual (the RMS of simulated − target over the
region, and for a uniform depth the mean's error as well).
"""

import dataclasses
import json
import math
import sys
from pathlib import Path
from typing import List, Optional

import numpy as np
from pydrake.common.yaml import yaml_dump_typed

from drake_polish.core.dwell import residual_figures
from drake_polish.results.catalogue import select
from drake_polish.results.folders import results_folder
from drake_polish.runs.path_report import engaged_time
from drake_polish.runs.run import RunOptions, run_scenario
from drake_polish.scenario import LoadedScenario, prepare_scenario
from drake_polish.scenario.dwell_plan import DwellPlan, plan_dwell, plan_figures

# plan.md's columns, in order: the catalogue's keys (its headings) of each iteration's row.
TABLE_KEYS = ("removal.residual_rms_um", "removal.residual_pv_um", "removal.mean_depth_um",
              "removal.target_mean_um", "removal.mean_error_pct",
              "removal.uniformity_rms_pct", "removal.coverage_pct", "path_time_s",
              "plan.force_rms_N", "plan.force_error_rms_N", "plan.predicted_residual_rms_um")


def has_plan(loaded: LoadedScenario) -> bool:
    """Whether a loaded scenario runs as a dwell plan's closed loop."""
    process = getattr(loaded.scenario, "process", None)
    return loaded.kind == "polishing" and process is not None and process.plan is not None


def achieved_press(plan: DwellPlan, trajectory, log: dict, times: np.ndarray):
    """(s, press) along the path of a run: the arc length of the reference's clock at each
    engaged sample (m) and the filtered sensor's press there (N, > 0)."""
    t0 = engaged_time(log, times)
    if t0 is None:
        return np.zeros(0), np.zeros(0)
    clock = trajectory.profile
    end = float(plan.knots[-1])
    s = np.array([clock.arc_length(t - t0) for t in times])
    keep = (times >= t0) & (s < end - 1e-9)
    return s[keep], -np.asarray(log["wrench"][2])[keep]


def iteration_row(plan: DwellPlan, run_metrics: dict, depth: np.ndarray,
                  s_press) -> dict:
    """One iteration's figures: the removal against the plan's target over the region,
    the run's own removal figures, and the press along the path (planned and achieved)."""
    figures = residual_figures(depth, plan.target, plan.region)
    removal = dict(run_metrics.get("removal", {}))
    s, press = s_press
    planned = np.interp(s, plan.knots, plan.force) if s.size else np.zeros(0)
    row = {"removal.residual_rms_um": figures["residual_rms_um"],
           "removal.residual_pv_um": figures["residual_pv_um"],
           "removal.mean_depth_um": figures["mean_depth_um"],
           "removal.target_mean_um": figures["target_mean_um"],
           "removal.mean_error_pct": figures["mean_error_pct"],
           "removal.uniformity_rms_pct": removal.get("uniformity_rms_pct"),
           "removal.coverage_pct": removal.get("coverage_pct"),
           "path_time_s": run_metrics.get("path_time_s"),
           "plan.force_rms_N": float(np.sqrt(np.mean(planned ** 2))) if s.size else None,
           "plan.force_error_rms_N": float(np.sqrt(np.mean((press - planned) ** 2)))
           if s.size else None,
           "plan.predicted_residual_rms_um": plan_figures(plan)["predicted_residual_rms_um"],
           "status": run_metrics.get("status", "completed"),
           "target_form_rms_um": figures["target_form_rms_um"],
           "target_form_pv_um": figures["target_form_pv_um"]}
    return row


def score(row: dict, uniform: bool) -> float:
    """How far an iteration is from the target (µm): its residual's RMS, and for a uniform
    depth its mean's error with it."""
    rms = row["removal.residual_rms_um"]
    if not uniform:
        return rms
    mean_error = row["removal.mean_depth_um"] - row["removal.target_mean_um"]
    return math.hypot(rms, mean_error)


def next_correction(plan: DwellPlan, depth: np.ndarray, gain: float,
                    uniform: bool) -> np.ndarray:
    """c_{k+1} = gain · (simulated_k − predicted_k) over the region (the module
    docstring)."""
    error = np.where(plan.region, depth - plan.predicted, 0.0)
    if not uniform:
        error[plan.region] -= error[plan.region].mean()
    return gain * error


def plan_table(rows: List[dict], best: int) -> str:
    """plan.md: one row per iteration, the chosen one marked."""
    metrics = select(TABLE_KEYS)
    head = "| iteration | status | " + " | ".join(m.heading for m in metrics) + " |"
    lines = [head, "|" + "---|" * (len(metrics) + 2)]
    for k, row in enumerate(rows):
        mark = f"**{k}** (chosen)" if k == best else str(k)
        lines.append(f"| {mark} | {row['status']} | " +
                     " | ".join(m.text(row.get(m.key)) for m in metrics) + " |")
    return "\n".join(lines) + "\n"


def _read_depth(folder: Path) -> Optional[np.ndarray]:
    path = folder / "removal.npz"
    if not path.is_file():
        return None
    with np.load(path) as data:
        return np.asarray(data["depth_m"], float)


def _read_log(folder: Path):
    path = folder / "log.npz"
    if not path.is_file():
        return None, None
    with np.load(path) as data:
        log = {k: np.asarray(data[k]) for k in data.files}
    return log, log.pop("time")


def run_dwell(loaded: LoadedScenario, out_dir: Path,
              options: RunOptions = RunOptions()) -> dict:
    """Runs a scenario's dwell plan in closed loop into out_dir (the module docstring);
    returns the metrics written to its metrics.json."""
    loaded = prepare_scenario(loaded)
    scenario, prepared = loaded.scenario, loaded.prepared
    plan_config = scenario.process.plan
    uniform = scenario.process.target.depth_um is not None
    options = dataclasses.replace(options, hold_viewer=False)
    plans, rows, depths, corrections, pressed = [], [], [], [], []
    correction = np.zeros_like(prepared.dwell.target)
    metrics = {}
    with results_folder(Path(out_dir), options.force) as tmp:
        (tmp / "scenario.yaml").write_text(yaml_dump_typed(scenario))
        for k in range(int(plan_config.iterations)):
            plan = prepared.dwell if k == 0 else plan_dwell(
                scenario, prepared.path, prepared.station.surface, correction,
                prepared.dwell.region)
            print(f"{scenario.name}: dwell iteration {k} -> {tmp.name}/iter_{k}",
                  file=sys.stderr)
            this = prepared.with_dwell(plan)
            folder = tmp / f"iter_{k}"
            run_metrics = run_scenario(dataclasses.replace(loaded, prepared=this), folder,
                                       options)
            depth = _read_depth(folder)
            log, times = _read_log(folder)
            if depth is None or log is None:
                rows.append({"status": run_metrics.get("status", "failed")})
                break
            s_press = achieved_press(plan, this.controller_config().trajectory, log, times)
            plans.append(plan)
            depths.append(depth)
            corrections.append(correction)
            pressed.append(s_press)
            rows.append(iteration_row(plan, run_metrics, depth, s_press))
            metrics = _summary(scenario, plans, rows, uniform)
            _write(tmp, metrics, rows, plans, depths, corrections)
            if rows[-1]["status"] != "completed":
                break
            correction = next_correction(plan, depth, plan_config.gain, uniform)
        if not plans:
            metrics = {"scenario": scenario.name, "status": rows[-1]["status"]
                       if rows else "failed", "iterations": rows}
            _write_json(tmp / "metrics.json", metrics)
        else:
            _draw(tmp, scenario.name, plans, depths, pressed, metrics)
    return metrics


def _summary(scenario, plans, rows, uniform) -> dict:
    """The parent's metrics.json: the chosen iteration's removal against the target, the
    plan's figures, and every iteration's row."""
    done = [k for k, row in enumerate(rows) if "removal.residual_rms_um" in row]
    best = min(done, key=lambda k: score(rows[k], uniform))
    chosen = rows[best]
    removal = {key.split(".", 1)[1]: chosen[key] for key in TABLE_KEYS
               if key.startswith("removal.")}
    statuses = [row["status"] for row in rows]
    status = next((s for s in statuses if s != "completed"), "completed")
    return {"scenario": scenario.name, "status": status,
            "reason": "" if status == "completed" else
            f"iteration {statuses.index(status)} {status} (its metrics.json says why)",
            "iterations_planned": int(scenario.process.plan.iterations),
            "iterations_run": len(rows), "best_iteration": best,
            "last_iteration": len(rows) - 1, "best_folder": f"iter_{best}",
            "removal": removal,
            "plan": {**plan_figures(plans[best]),
                     "force_rms_N": chosen["plan.force_rms_N"],
                     "force_error_rms_N": chosen["plan.force_error_rms_N"],
                     "initial_form_rms_um": chosen["target_form_rms_um"],
                     "initial_form_pv_um": chosen["target_form_pv_um"]},
            "iterations": rows}


def _write_json(path: Path, value):
    from drake_polish.runs.run import _json_safe
    path.write_text(json.dumps(_json_safe(value), indent=2) + "\n")


def _write(folder: Path, metrics, rows, plans, depths, corrections):
    """metrics.json, plan.md and dwell.npz as they stand after an iteration (so that a run
    stopped later keeps what was done)."""
    _write_json(folder / "metrics.json", metrics)
    (folder / "plan.md").write_text(
        f"# {metrics['scenario']}: the dwell plan's iterations\n\n"
        + plan_table(rows, metrics["best_iteration"]))
    last = plans[-1]
    np.savez_compressed(
        folder / "dwell.npz", x_m=last.x_m, y_m=last.y_m, region=last.region,
        knots=last.knots, force=np.array([p.force for p in plans]),
        feed=np.array([p.feed for p in plans]), target=np.array([p.target for p in plans]),
        predicted=np.array([p.predicted for p in plans]), simulated=np.array(depths),
        correction=np.array(corrections))


def _draw(folder: Path, name: str, plans, depths, pressed, metrics):
    """The two figures (a figure that fails is a warning, never the run's loss)."""
    from drake_polish.views.dwell_plots import plot_dwell_force, plot_dwell_maps
    best = metrics["best_iteration"]
    views = (("plots/dwell_force.png", lambda: plot_dwell_force(
                plans, pressed, folder / "plots" / "dwell_force.png", name)),
             ("plots/dwell_maps.png", lambda: plot_dwell_maps(
                plans[best], depths[best], folder / "plots" / "dwell_maps.png",
                f"{name}, iteration {best}")))
    for what, draw in views:
        try:
            draw()
        except Exception as e:  # noqa: BLE001 -- a view of the results, not the results
            metrics.setdefault("warnings", []).append(
                f"{what} was not written ({type(e).__name__}: {e})")
            print(f"warning: {metrics['warnings'][-1]}", file=sys.stderr)
            _write_json(folder / "metrics.json", metrics)


__all__ = ["TABLE_KEYS", "achieved_press", "has_plan", "iteration_row", "next_correction",
           "plan_table", "run_dwell", "score"]
