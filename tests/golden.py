"""Golden values of the shipped scenes: the numbers the manual quotes, computed again from
a run of each scene as a user gets it (the case file, meshed and translated as the workflow
does, run by the solver), and compared with the values stored in tests/golden/values.json.

    .venv/bin/python tests/golden.py            # run every scene, print against the stored
    .venv/bin/python tests/golden.py --write    # ... and store what this run gives
    .venv/bin/python tests/golden.py --markdown # the stored values as the manual's table
    .venv/bin/python tests/golden.py --processes 2  # each scene on 2 MPI processes

Each stored quantity carries its tolerance and why: a count must be equal; a smooth
quantity (a pressure level, a minimum of det F, a mean) is held to a relative 1e-6, far
above the round-off in which two runs of the same program on this kind of machine differ
(none, or a flipped Newton iteration at the 1e-8 relative tolerance of its residual) and
far below what any change of the model or its discretisation moves (SUPG moves the
physiological scene's pressures by 0.7 %); the peak of a spiky signal (the largest TL - FL
pressure difference, set by a few steps) is marked sensitive and held to 1e-3, and an
average of counts (Newton iterations per step) to 1e-2. A run that
changes one of them on purpose rewrites the file with --write, and the manual with it.
"""

from __future__ import annotations

import argparse
import copy
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "workflow" / "scripts"))
import solver_parameters  # noqa: E402
from meshing import load_params, write_mesh  # noqa: E402
from postprocess.cycles import Probes, cycle_quantities  # noqa: E402
from postprocess.solver_output import read_table  # noqa: E402
from postprocess.timeseries import case_dataset  # noqa: E402

VALUES = Path(__file__).with_name("golden") / "values.json"
SOLVER = ROOT / "build" / "solver" / "aortic_solver"
MMHG = 133.322387415  # Pa

# Each scene: its case file, the entries a golden run sets (a shorter end, no snapshots),
# and what is read from it.
SCENES = {
    "dissection": {
        "case": "dissection",
        "set": {"output.times": []},
        "about": "the default scene (make run), whole: 900 steps of 1 ms",
    },
    "dissection_physiological_cycle1": {
        "case": "dissection_physiological",
        "set": {"time.end": 1.0, "output.times": []},
        "about": "the physiological scene's first cardiac cycle (500 steps of 2 ms)",
    },
    "dissection_tear_growth": {
        "case": "dissection_tear_growth",
        "set": {"time.end": 0.22, "output.times": []},
        "about": "the tear grown by the stress, to 0.22 s, where its growth has stopped",
    },
    "dissection_physiological_3d": {
        "case": "dissection_physiological_3d",
        "set": {"time.end": 0.01, "output.times": []},
        "about": "the 3D physiological scene's first 5 steps of 2 ms",
    },
    "dissection_tbad_acute": {
        "case": "dissection_tbad_acute",
        "set": {"time.end": 0.01, "output.times": []},
        "about": "the acute type B dissection's (the septum flap's) first 5 steps of 2 ms",
    },
    "dissection_tbad_acute_curved": {
        "case": "dissection_tbad_acute_curved",
        "set": {"time.end": 0.01, "output.times": []},
        "about": "the acute type B dissection in the curved vessel, its first 5 steps of 2 ms",
    },
}


def set_entry(case: dict, dotted: str, value) -> None:
    *parents, last = dotted.split(".")
    node = case
    for key in parents:
        node = node[int(key)] if isinstance(node, list) else node[key]
    node[last] = value


def run_scene(name: str, folder: Path, processes: int = 1) -> Path:
    """The scene run into folder/out as the workflow runs it (on `processes` MPI processes
    of one thread each, or one process of two threads); the output folder."""
    scene = SCENES[name]
    case = copy.deepcopy(yaml.safe_load(
        (ROOT / "config" / "cases" / f"{scene['case']}.yaml").read_text()))
    for dotted, value in scene["set"].items():
        set_entry(case, dotted, value)
    folder.mkdir(parents=True, exist_ok=True)
    mesh = folder / "mesh.msh"
    write_mesh(case["geometry"], load_params(case["geometry"], case["mesh"]), mesh)
    prm = folder / "case.prm"
    prm.write_text(solver_parameters.case_prm(case, mesh, folder / "out"))
    launcher, threads, env = [], 2, None
    if processes > 1:
        launcher = [shutil.which("mpirun") or "mpirun", "-np", str(processes), "--oversubscribe"]
        threads = 1
        env = {**os.environ, "OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1",
               "OMPI_MCA_btl_vader_single_copy_mechanism": "none"}
    run = subprocess.run([*launcher, str(SOLVER), str(prm), "--set", f"Output/Threads={threads}"],
                         capture_output=True, text=True, cwd=folder, env=env)
    if run.returncode != 0:
        raise RuntimeError(f"{name}: the solver ended with {run.returncode}: {run.stderr}")
    (folder / "solve.log").write_text(run.stdout)
    return folder / "out"


def _columns(out: Path) -> dict[str, np.ndarray]:
    columns, rows = read_table(out / "statistics.txt")
    return {c.name: rows[:, k] for k, c in enumerate(columns)}


def quantities(name: str, out: Path) -> dict[str, float]:
    """What the manual quotes of the scene, in SI units (counts as numbers)."""
    c = _columns(out)
    t = c["time"]
    q = {"newton_iterations_per_step": float(c["newton_iterations"].mean()),
         "jacobians_per_step": float(c["jacobian_builds"].mean()),
         "time_step_cuts": float(c["time_step_cuts"].sum()),
         "min_J_fluid": float(c["min_J_fluid"].min()),
         "min_J_solid": float(c["min_J_solid"].min()),
         "p_max": float(c["p_max"].max()),
         "v_max": float(c["v_max"].max())}
    if "converted_cells" in c:
        q["converted_cells_first_step"] = float(c["converted_cells"][0])
        q["converted_cells_end"] = float(c["converted_cells"][-1])
        q["false_lumen_area_end"] = float(c["false_lumen_area_cur"][-1])
    q["time_of_min_J_fluid"] = float(t[np.argmin(c["min_J_fluid"])])
    # the rest of the run's summary (postprocess/timeseries.py), as the README shows it
    q["newton_iterations_most"] = float(c["newton_iterations"].max())
    q["time_of_newton_iterations_most"] = float(t[np.argmax(c["newton_iterations"])])
    q["time_of_min_J_solid"] = float(t[np.argmin(c["min_J_solid"])])
    if "min_J_converted" in c and np.isfinite(c["min_J_converted"]).any():  # cells converted
        q["min_J_converted"] = float(c["min_J_converted"].min())
        q["time_of_min_J_converted"] = float(t[np.argmin(c["min_J_converted"])])
    # (a false lumen that is fluid from the start and never grows has no converted area)
    if "false_lumen_area_ref" in c and (c["false_lumen_area_ref"] > 0).any():
        ref, cur = c["false_lumen_area_ref"], c["false_lumen_area_cur"]
        q["false_lumen_area_ref_end"] = float(ref[-1])
        q["false_lumen_area_largest_change"] = float(np.max(np.abs(cur[ref > 0] / ref[ref > 0] - 1)))
    if "converted_length" in c:
        q["converted_length_end"] = float(c["converted_length"][-1])
        if np.isfinite(c["front_position"][-1]):  # a front exists once a cell converted
            q["front_position_end"] = float(c["front_position"][-1])
    if name == "dissection_physiological_cycle1":
        case = yaml.safe_load((ROOT / "config" / "cases" / "dissection_physiological.yaml")
                              .read_text())
        roles = case["output"]["probe_roles"]
        ds = case_dataset(out)
        row = cycle_quantities(ds, case["inflow"]["waveform"]["period"],
                               Probes(roles["flap"], roles["true_lumen"],
                                      roles["false_lumen"]))[0]
        for key in ("true_lumen_pressure_systolic", "true_lumen_pressure_diastolic",
                    "true_lumen_pressure_mean", "false_lumen_pressure_systolic",
                    "false_lumen_pressure_mean", "lumen_pressure_difference_largest",
                    "lumen_pressure_difference_mean", "flap_uy_peak_to_peak",
                    "false_lumen_flow_fraction"):
            q[key] = row[key]
    return q


# Counts are equal; the sensitive ones are peaks of spiky signals (see the module's text).
COUNTS = {"time_step_cuts", "converted_cells_first_step", "converted_cells_end",
          "newton_iterations_most"}
SENSITIVE = {"lumen_pressure_difference_largest", "v_max"}
AVERAGE_COUNTS = {"newton_iterations_per_step", "jacobians_per_step"}


def tolerance(quantity: str) -> tuple[float, str]:
    if quantity in COUNTS:
        return 0.0, "a count: equal"
    if quantity in AVERAGE_COUNTS:
        return 1e-2, ("an average of integer counts: a Newton iteration that one run's "
                      "round-off flips moves it by 1/steps; a regression of a tenth of an "
                      "iteration per step moves it by 2 %")
    if quantity in SENSITIVE:
        return 1e-3, "sensitive: the peak of a spiky signal, set by a few steps"
    return 1e-6, "smooth: round-off and Newton's tolerance lie far below"


def compare(stored: dict, got: dict) -> list[str]:
    """The quantities that differ from their stored values by more than their tolerance."""
    missed = []
    for quantity, entry in stored.items():
        value, tol = entry["value"], entry["tolerance"]
        if quantity not in got:
            missed.append(f"{quantity}: not computed")
            continue
        allowed = tol * max(abs(value), 1e-300)
        if abs(got[quantity] - value) > allowed:
            missed.append(f"{quantity}: {got[quantity]:.10g}, stored {value:.10g} "
                          f"(relative tolerance {tol:g}: {entry['why']})")
    return missed


UNITS = {"p_max": "Pa", "v_max": "m/s", "false_lumen_area_end": "m^2",
         "converted_length_end": "m", "front_position_end": "m", "time_of_min_J_fluid": "s",
         "time_of_min_J_solid": "s", "time_of_min_J_converted": "s",
         "time_of_newton_iterations_most": "s", "false_lumen_area_ref_end": "m^2",
         "flap_uy_peak_to_peak": "m", "lumen_pressure_difference_largest": "Pa",
         "lumen_pressure_difference_mean": "Pa"}


def markdown(stored: dict) -> str:
    """The stored values as a Markdown table, one row per scene and quantity."""
    lines = ["| scene | quantity | stored value | tolerance (relative) |", "|---|---|---|---|"]
    for name, scene in stored["scenes"].items():
        for quantity, entry in scene["quantities"].items():
            unit = UNITS.get(quantity, "Pa" if quantity.endswith(
                ("_systolic", "_diastolic", "_mean")) and "pressure" in quantity else "1")
            tol = "equal" if entry["tolerance"] == 0 else f"{entry['tolerance']:g}"
            lines.append(f"| {name} | {quantity} [{unit}] | {entry['value']:.6g} | {tol} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true", help="store what this run gives")
    parser.add_argument("--markdown", action="store_true",
                        help="print the stored values as a Markdown table, run nothing")
    parser.add_argument("--scenes", nargs="*", default=list(SCENES))
    parser.add_argument("--folder", type=Path, default=ROOT / "results" / "golden")
    parser.add_argument("--processes", type=int, default=1,
                        help="MPI processes per run (mpirun; one thread each); the stored "
                             "values hold on any number, to their tolerances")
    args = parser.parse_args(argv)
    if args.processes > 1 and args.write:
        parser.error("--write stores the values of one process; leave out --processes")
    stored = json.loads(VALUES.read_text()) if VALUES.exists() else {"scenes": {}}
    if args.markdown:
        print(markdown(stored))
        return 0
    failed = False
    for name in args.scenes:
        got = quantities(name, run_scene(name, args.folder / name, args.processes))
        old = stored["scenes"].get(name, {}).get("quantities", {})
        for quantity, value in got.items():
            before = old.get(quantity, {}).get("value")
            print(f"{name:34s} {quantity:36s} {value:.10g}"
                  + (f"  (stored {before:.10g})" if before is not None else ""))
        missed = compare(old, got)
        failed = failed or bool(missed)
        for line in missed:
            print(f"  differs: {line}")
        if args.write:
            stored["scenes"][name] = {
                "case": SCENES[name]["case"], "set": SCENES[name]["set"],
                "about": SCENES[name]["about"],
                "quantities": {quantity: {"value": value, "tolerance": tolerance(quantity)[0],
                                          "why": tolerance(quantity)[1]}
                               for quantity, value in got.items()}}
    if args.write:
        stored["description"] = ("Golden values of the shipped scenes (tests/golden.py, "
                                 "tests/test_golden.py): SI units (Pa, m, m^2, m^2/s, 1); "
                                 "each with its relative tolerance and why.")
        VALUES.parent.mkdir(exist_ok=True)
        VALUES.write_text(json.dumps(stored, indent=1) + "\n")
        print(f"wrote {VALUES}")
    return 1 if failed and not args.write else 0


if __name__ == "__main__":
    sys.exit(main())
