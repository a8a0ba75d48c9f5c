"""The scaling benchmark (target `scaling`, postprocess/scaling.py): the growth of the
linear iterations per Newton iteration per refinement and from 1 to N processes, judged
against targets, on tables whose figures are known, and the small study through the
workflow: the paper's case on levels 0 and 1, on 1 and 2 processes, its first 2 ms with
FGMRES.

Whether the targets are met is not asserted: that is the benchmark's verdict on the
preconditioner (today it misses the level target, the manual's "3D and MPI" says by how
much). What is asserted is that the table holds what
the solver recorded, that the growth factors are its ratios, and that the verdict (the exit
status) fails exactly when a factor exceeds its target.
"""

from __future__ import annotations

import csv
import math
import re
import subprocess
import sys

import pytest
import yaml

from conftest import ROOT
from postprocess.__main__ import main
from postprocess.scaling import growth_factors, missed_growth, scaling_run
from test_workflow import _jobs, make_workdir, snakemake

LEVEL_TARGET, PROCESS_TARGET = 1.3, 1.2  # 1: the targets, as config/config.yaml's

# The small study of `make test`: the paper's case (config/cases/dissection.yaml) itself.
SMALL_STUDY = f"""
scaling:
  level_growth_target: {LEVEL_TARGET}
  process_growth_target: {PROCESS_TARGET}
  studies:
    paper:
      base: dissection
      set: {{time.end: 0.002, output.times: []}}   # s: two steps of 1 ms
      resolutions: {{level0: 0, level1: 1}}
      variants:
        fgmres:
          processes: [1, 2]
          settings: {{Linear solver/Solver: FGMRES}}
"""


def fake_run(folder, *, processes=1, dofs=1000, newton=(4, 3), linear=(40, 30),
             start_row=False):
    """A run's three files: statistics.txt (with linear_iterations unless ``linear`` is
    None, and the row of the state it starts from if ``start_row``), timing.txt and
    resources.txt (2 kB per DoF in all)."""
    folder.mkdir(parents=True)
    names = "time[s] newton_iterations[1] wall_time[s]" + (
        " linear_iterations[1]" if linear is not None else "")
    rows = ["0.13 0 0" + (" 0" if linear is not None else "")] if start_row else []
    for k, n in enumerate(newton):
        rows.append(f"{0.131 + 0.001 * k:.3f} {n} 0.5" + (
            f" {linear[k]}" if linear is not None else ""))
    (folder / "statistics.txt").write_text(names + "\n" + "\n".join(rows) + "\n")
    (folder / "timing.txt").write_text(
        "part calls[1] wall_time[s]\nassembly:residual 7 0.7\nlinear:solve 7 0.3\n")
    memory = 2e-3 * dofs  # MB
    (folder / "resources.txt").write_text(
        "processes[1] cells[1] dofs[1] peak_memory_largest[MB] peak_memory_all[MB] "
        f"linear_iterations[1]\n{processes} {dofs // 20} {dofs} {memory / processes} {memory} "
        f"{sum(linear or ())}\n")
    return folder


def fake_study(tmp_path, level1_linear=(52, 39), np2_linear=(44, 33)):
    """Two levels on 1 process and level 0 on 2: 10 linear iterations per Newton iteration
    on level 0 and 13 on level 1 (1.3 times), 11 on 2 processes (1.1 times)."""
    return [f"paper/level0:fgmres={fake_run(tmp_path / 'l0_np1')}",
            f"paper/level1:fgmres={fake_run(tmp_path / 'l1_np1', dofs=4000, linear=level1_linear)}",
            f"paper/level0:fgmres={fake_run(tmp_path / 'l0_np2', processes=2, linear=np2_linear)}"]


def read_rows(path):
    with open(path, newline="") as f:
        return [{k.split("[")[0]: v for k, v in row.items()} for row in csv.DictReader(f)]


def test_the_growth_is_the_ratio_of_linear_iterations_per_newton_iteration(tmp_path):
    runs = [scaling_run(folder, names.split(":")[0].split("/")[1], "fgmres", "paper")
            for names, folder in (a.split("=") for a in fake_study(tmp_path))]
    assert [r.linear_per_newton for r in runs] == pytest.approx([10, 13, 11])
    growths = growth_factors(runs, LEVEL_TARGET, PROCESS_TARGET)
    assert [(g.kind, g.base.key, g.to.key) for g in growths] == [
        ("level", runs[0].key, runs[1].key), ("processes", runs[0].key, runs[2].key)]
    assert [g.factor for g in growths] == pytest.approx([1.3, 1.1])
    assert missed_growth(growths) == []  # at the target is not above it
    tight = growth_factors(runs, 1.29, 1.09)
    assert len(missed_growth(tight)) == 2
    assert "level0 -> level1 on 1 process: 10 -> 13 linear" in missed_growth(tight)[0]
    assert "1.300 times (target: at most 1.29)" in missed_growth(tight)[0]
    assert "level0 on 1 -> 2 processes" in missed_growth(tight)[1]


def test_the_verdict_fails_exactly_when_a_factor_exceeds_its_target(tmp_path, capsys):
    out = tmp_path / "scaling.csv"
    targets = ["--level-growth-target", "1.3", "--process-growth-target", "1.2"]
    assert main(["scaling", *fake_study(tmp_path / "within"), *targets, "-o", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "verdict: 2 of 2 growth factors within their targets" in printed
    assert "target missed" not in printed and "B/DoF" in printed and "s/step" in printed
    rows = read_rows(out)
    assert [r["level_growth"] for r in rows] == ["nan", "1.3", "nan"]
    assert float(rows[2]["process_growth"]) == pytest.approx(1.1)
    assert float(rows[0]["bytes_per_dof"]) == pytest.approx(2000)
    # 14 linear iterations per Newton iteration on level 1: 1.4 times, above 1.3
    assert main(["scaling", *fake_study(tmp_path / "level", level1_linear=(56, 42)), *targets,
                 "-o", str(out)]) == 4
    printed = capsys.readouterr().out
    assert "verdict: 1 of 2 growth factors within their targets, 1 missed" in printed
    missed = [line for line in printed.splitlines() if line.startswith("target missed: ")]
    assert len(missed) == 1 and "paper, fgmres, level0 -> level1" in missed[0]
    assert "1.400 times (target: at most 1.3)" in missed[0]
    # 13 on 2 processes: 1.3 times, above 1.2
    assert main(["scaling", *fake_study(tmp_path / "np", np2_linear=(52, 39)), *targets,
                 "-o", str(out)]) == 4
    assert "level0 on 1 -> 2 processes" in capsys.readouterr().out
    # without targets nothing is missed
    assert main(["scaling", *fake_study(tmp_path / "none", np2_linear=(52, 39)),
                 "-o", str(out)]) == 0


def test_a_direct_solver_and_a_started_run(tmp_path, capsys):
    """A direct solver's runs have no linear iterations and so no growth; the row of the
    state a run starts from (Time/Initial state) is no step."""
    started = scaling_run(fake_run(tmp_path / "started", start_row=True), "level0", "fgmres")
    assert (started.steps, started.newton_per_step, started.linear_per_newton) == (2, 3.5, 10)
    direct = [f"level0:mumps={fake_run(tmp_path / 'd0', linear=None)}",
              f"level1:mumps={fake_run(tmp_path / 'd1', dofs=4000, linear=None)}"]
    assert main(["scaling", *direct, "--level-growth-target", "0.5",
                 "-o", str(tmp_path / "x.csv")]) == 0
    assert "growth: nothing to judge" in capsys.readouterr().out
    assert read_rows(tmp_path / "x.csv")[1]["linear_per_newton"] == "nan"


def recorded_iterations(folder):
    """Linear iterations per Newton iteration as the solver's statistics.txt records them,
    read here on its own: the sums of its two columns over the run's rows."""
    lines = (folder / "statistics.txt").read_text().split("\n")
    header = lines[0].split()
    rows = [line.split() for line in lines[1:] if line.strip()]
    newton = sum(float(r[header.index("newton_iterations[1]")]) for r in rows)
    linear = sum(float(r[header.index("linear_iterations[1]")]) for r in rows)
    return linear / newton, len(rows)


def test_the_small_study_records_what_the_solver_did_and_judges_its_growth(tmp_path):
    """`snakemake scaling` on the small study (one test, so that pytest's workers do not
    run it twice)."""
    workdir = make_workdir(tmp_path / "project")
    config = workdir / "config" / "config.yaml"
    config.write_text(config.read_text() + SMALL_STUDY)
    run = snakemake(workdir, "--cores", "2", "scaling")
    results = workdir / "results" / "scaling"
    assert (results / "scaling.csv").is_file(), run.output
    rows = {(r["resolution"], int(r["processes"])): r for r in read_rows(results / "scaling.csv")}
    assert set(rows) == {("level0", 1), ("level0", 2), ("level1", 1), ("level1", 2)}
    recorded = {}
    for (resolution, processes), row in rows.items():
        assert (row["study"], row["variant"]) == ("paper", "fgmres")
        folder = results / "paper" / resolution / f"fgmres_np{processes}"
        per_newton, steps = recorded_iterations(folder)
        assert int(row["steps"]) == steps == 2
        assert float(row["linear_per_newton"]) == pytest.approx(per_newton, rel=1e-12)
        assert per_newton > 1  # FGMRES ran
        log = (folder / "solve.log").read_text()
        assert ("on 2 MPI processes" in log) == (processes == 2)
        assert float(row["wall_per_step"]) > 0 and float(row["bytes_per_dof"]) > 0
        recorded[resolution, processes] = per_newton
    assert int(rows["level1", 1]["dofs"]) > 3 * int(rows["level0", 1]["dofs"])
    # the growth factors: ratios of the recorded counts
    level, process = [], []
    for processes in (1, 2):
        level.append(recorded["level1", processes] / recorded["level0", processes])
        assert float(rows["level1", processes]["level_growth"]) == pytest.approx(level[-1])
        assert rows["level0", processes]["level_growth"] == "nan"
    for resolution in ("level0", "level1"):
        process.append(recorded[resolution, 2] / recorded[resolution, 1])
        assert float(rows[resolution, 2]["process_growth"]) == pytest.approx(process[-1])
        assert rows[resolution, 1]["process_growth"] == "nan"
    # the verdict: the target fails exactly when a factor exceeds its target
    log = (results / "logs" / "scaling.log").read_text()
    missed = sum(f > LEVEL_TARGET for f in level) + sum(f > PROCESS_TARGET for f in process)
    assert "growth of the linear iterations per Newton iteration" in log
    assert len(re.findall(r"^target missed: paper, fgmres, ", log, re.M)) == missed, log
    assert (run.returncode != 0) == (missed > 0), run.output
    assert f"verdict: {4 - missed} of 4 growth factors within their targets" in log

    # the target's own command on these runs: exit 0 with targets above every factor, 4
    # with one below the smallest
    def verdict(level_target, process_target):
        runs = [f"paper/{r}:fgmres=results/scaling/paper/{r}/fgmres_np{p}" for r, p in rows]
        return subprocess.run(
            [sys.executable, "-m", "postprocess", "scaling", *runs, "--level-growth-target",
             str(level_target), "--process-growth-target", str(process_target),
             "-o", str(tmp_path / "scaling.csv")], cwd=workdir, capture_output=True,
            text=True).returncode

    assert verdict(1.01 * max(level), 1.01 * max(process)) == 0
    assert verdict(0.99 * min(level), 1.01 * max(process)) == 4
    assert verdict(1.01 * max(level), 0.99 * min(process)) == 4


def test_the_configured_studies_plan_their_runs(tmp_path):
    """config/config.yaml's studies, planned: a run per level, variant and process count,
    one spin-up per level of a study with a start, its runs from that checkpoint."""
    workdir = make_workdir(tmp_path)
    (workdir / "config" / "config.yaml").write_text((ROOT / "config" / "config.yaml").read_text())
    studies = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())["scaling"]["studies"]
    runs = sum(len(s["resolutions"]) * len(v.get("processes", [1]))
               for s in studies.values() for v in s["variants"].values())
    run = snakemake(workdir, "-n", "-p", "scaling")
    assert run.returncode == 0, run.output
    # a study refined by the solver spins up its coarsest level only
    spin_ups = sum(1 if s.get("refined_by") == "solver" else len(s["resolutions"])
                   for s in studies.values() if "start" in s)
    assert _jobs(run, "scaling_run") == runs and _jobs(run, "scaling_spin_up") == spin_ups > 0
    start = studies["physiological"]["start"]  # s
    assert f"--set 'Time/End time={start:g}'" in run.output
    assert "--set 'Output/Checkpoint interval=65'" in run.output  # 0.13 s in steps of 2 ms
    assert ("--set 'Time/Initial state=results/scaling/physiological/level0/spin_up/"
            "checkpoint.bin'") in run.output
    assert "mpirun -np 8 --oversubscribe" in run.output
    # the 3D study's level 1: level 0's mesh refined by p4est, from level 0's spin-up
    assert studies["physiological_3d"]["refined_by"] == "solver"
    level1 = [block for block in run.output.split("rule scaling_run:")
              if "study=physiological_3d, resolution=level1" in block]
    assert level1 and all(
        "--set 'Mesh/Global refinements=1'" in block and
        "Time/Initial state=results/scaling/physiological_3d/level0/spin_up/checkpoint.bin"
        in block for block in level1), run.output
    assert "physiological_3d/level1/spin_up" not in run.output
    one = snakemake(workdir, "-n", "scaling", "--config", "scaling_studies=paper")
    assert one.returncode == 0, one.output
    assert _jobs(one, "scaling_run") == sum(
        len(studies["paper"]["resolutions"]) * len(v["processes"])
        for v in studies["paper"]["variants"].values())
    assert _jobs(one, "scaling_spin_up") == 0
    unknown = snakemake(workdir, "-n", "scaling", "--config", "scaling_studies=nothing")
    assert unknown.returncode != 0 and "scaling_studies: no study 'nothing'" in unknown.output


def test_a_run_on_several_processes_is_the_cluster_executors_mpi_job(tmp_path):
    """On SLURM a scaling run on N processes is an MPI job as a case's solve is
    (tests/test_workflow_mpi.py): N tasks of one CPU, the cluster's launcher as its mpi
    resource and in its command; a run on one process has neither (the executor would
    take it for an MPI job) and keeps its threads."""
    workdir = make_workdir(tmp_path)
    (workdir / "config" / "config.yaml").write_text(f"default_case: tiny\n{SMALL_STUDY}")
    run = snakemake(workdir, "-n", "-p", "scaling",
                    "--config", "mpi_launcher=srun --mpi=pmix -n {processes}")
    assert run.returncode == 0, run.output
    jobs = {}  # processes -> resources of the run
    for block in run.output.split("rule scaling_run:")[1:]:
        lines = [line.strip() for line in block.splitlines()]
        wildcards = next(line for line in lines if line.startswith("wildcards:"))
        processes = int(wildcards.split("processes=")[1].split(",")[0])
        resources = next(line for line in lines if line.startswith("resources:"))
        jobs.setdefault(processes, []).append(set(resources.split(": ", 1)[1].split(", ")))
    assert set(jobs) == {1, 2}, run.output
    for resources in jobs[2]:
        assert {"tasks=2", "mpi=srun --mpi=pmix -n 2", "cpus_per_task=1"} <= resources
    for resources in jobs[1]:
        assert "tasks=1" in resources
        assert not any(r.startswith(("mpi=", "cpus_per_task=")) for r in resources), resources
    assert "srun --mpi=pmix -n 2 " in run.output


@pytest.mark.parametrize("old, new, message", [
    ("level1: 1}", "level2: 2}", "resolutions: the mesh levels [0, 2] are not consecutive"),
    ("      set:", "      start: 0.0015\n      set:",  # s: between the steps of 1 ms
     "scaling.studies.paper.start: 0.0015 s is not a time step"),
    ("      set:", "      start: 0.001\n      refined_by: solver\n      set:",  # s
     "scaling.studies.paper.refined_by: solver with a start: the case's failure zones"),
])
def test_a_bad_study_is_refused_before_any_job(tmp_path, old, new, message):
    workdir = make_workdir(tmp_path)
    (workdir / "config" / "config.yaml").write_text(
        f"default_case: tiny\n{SMALL_STUDY.replace(old, new)}")
    run = snakemake(workdir, "-n", "scaling")
    assert run.returncode != 0 and message in run.output, run.output


def workdir_with_studies(tmp_path, studies):
    """A scratch project whose config has these scaling studies (YAML, indented as
    entries of ``scaling.studies``) and the issue's targets."""
    workdir = make_workdir(tmp_path)
    config = workdir / "config" / "config.yaml"
    config.write_text(config.read_text() + f"""
scaling:
  level_growth_target: {LEVEL_TARGET}
  process_growth_target: {PROCESS_TARGET}
  studies:{studies}""")
    return workdir


def test_a_study_with_a_start_runs_from_its_spin_up(tmp_path):
    """The tiny case from rest to 1 ms (its spin-up, the direct solver), then FGMRES from
    that checkpoint to 3 ms: the run's table starts at 1 ms, and its two steps are counted."""
    workdir = workdir_with_studies(tmp_path, """
    started:
      base: tiny
      start: 0.001
      resolutions: {level0: 0}
      variants:
        fgmres: {settings: {Linear solver/Solver: FGMRES}}
""")
    run = snakemake(workdir, "--cores", "2", "scaling")
    assert run.returncode == 0, run.output
    folder = workdir / "results" / "scaling" / "started" / "level0"
    assert "Initial state:" in (folder / "fgmres_np1" / "solve.log").read_text()
    times = [float(line.split()[0]) for line in
             (folder / "fgmres_np1" / "statistics.txt").read_text().splitlines()[1:]]
    assert times == pytest.approx([0.001, 0.002, 0.003])
    spin_up = (folder / "spin_up" / "statistics.txt").read_text().splitlines()[1:]
    assert len(spin_up) == 1 and math.isclose(float(spin_up[0].split()[0]), 0.001)
    row, = read_rows(workdir / "results" / "scaling" / "scaling.csv")
    assert int(row["steps"]) == 2
    assert float(row["linear_per_newton"]) == pytest.approx(
        recorded_iterations(folder / "fgmres_np1")[0])
    assert "growth: nothing to judge" in run.output


def test_a_study_refined_by_the_solver_starts_every_level_from_the_coarsest(tmp_path):
    """Refined by the solver, both levels read level 0's mesh and p4est refines it once for
    level 1 (four times the cells); only level 0 spins up, and level 1 starts from that
    checkpoint interpolated onto its cells, at the same time. The physiological scene (2D,
    704 cells), two steps of 2 ms from rest and two from there: a case with failure zones
    starts only from a checkpoint on its own mesh."""
    workdir = workdir_with_studies(tmp_path, """
    refined:
      base: dissection_physiological
      start: 0.004
      refined_by: solver
      set: {time.end: 0.008, output.times: []}
      resolutions: {level0: 0, level1: 1}
      variants:
        fgmres: {settings: {Linear solver/Solver: FGMRES}}
""")
    run = snakemake(workdir, "--cores", "2", "scaling")
    study = workdir / "results" / "scaling" / "refined"
    assert (study.parent / "scaling.csv").is_file(), run.output
    assert (study / "level0" / "spin_up" / "checkpoint.bin").is_file()
    assert not (study / "level1" / "spin_up").exists()
    assert (study / "level0" / "mesh.msh").read_bytes() == (study / "level1" / "mesh.msh").read_bytes()
    rows = {r["resolution"]: r for r in read_rows(study.parent / "scaling.csv")}
    assert int(rows["level1"]["cells"]) == 4 * int(rows["level0"]["cells"])
    assert int(rows["level1"]["dofs"]) > 3 * int(rows["level0"]["dofs"])
    log = (study / "level1" / "fgmres_np1" / "solve.log").read_text()
    assert "level0/spin_up/checkpoint.bin" in log, log
    times = [float(line.split()[0]) for line in
             (study / "level1" / "fgmres_np1" / "statistics.txt").read_text().splitlines()[1:]]
    assert times == pytest.approx([0.004, 0.006, 0.008])
    assert float(rows["level1"]["level_growth"]) == pytest.approx(
        recorded_iterations(study / "level1" / "fgmres_np1")[0]
        / recorded_iterations(study / "level0" / "fgmres_np1")[0])
