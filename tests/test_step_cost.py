"""The step-cost study: its arithmetic on a run whose figures are known, its refusals, and
the study on the tiny case through the workflow, where reusing the direct solver's
symbolic analysis and limiting OpenBLAS's threads must leave the run's numbers as they were
(the same factors, only cheaper)."""

from __future__ import annotations

import csv

import pytest

from postprocess.__main__ import main
from postprocess.solver_output import SolverOutputError, read_table
from postprocess.step_cost import missed_counts, missed_targets, step_cost
from test_workflow import make_workdir, snakemake


def fake_run(folder, *, wall=(0.5, 0.3), newton=(4, 2), jacobians=(1, 0),
             timing="assembly:residual 8 0.08\nassembly:Jacobian 1 0.05\n"
                    "linear:factorization 1 0.1\nlinear:back-substitution 8 0.04\n"
                    "linear:solve 6 0.06\n"):
    folder.mkdir(parents=True)
    rows = "".join(f"{0.001 * (k + 1)} {n} {j} {w}\n"
                   for k, (n, j, w) in enumerate(zip(newton, jacobians, wall)))
    (folder / "statistics.txt").write_text(
        "time[s] newton_iterations[1] jacobian_builds[1] wall_time[s]\n" + rows)
    (folder / "timing.txt").write_text("part calls[1] wall_time[s]\n" + timing)
    (folder / "solve.log").write_text("Mesh: 700 cells, 13728 DoFs (Q2^2 x Q2^2 x P1disc)\n")
    return folder


def test_the_floor_is_a_residual_and_a_back_substitution_per_newton_iteration(tmp_path):
    run = fake_run(tmp_path / "run")
    cost = step_cost(run, run / "solve.log", "default", "tuned")
    assert (cost.cells, cost.dofs, cost.steps) == (700, 13728, 2)
    assert cost.step_wall_s == pytest.approx(0.4)
    assert cost.newton_per_step == pytest.approx(3.0)
    assert cost.jacobians_per_step == pytest.approx(0.5)
    assert cost.residual_ms == pytest.approx(10.0)
    assert cost.back_substitution_ms == pytest.approx(5.0)
    # 3 iterations x (10 ms + 5 ms) = 45 ms against 400 ms
    assert cost.floor_s == pytest.approx(0.045)
    assert cost.ratio_to_floor == pytest.approx(0.4 / 0.045)
    assert missed_targets([cost], "tuned", 10.0) == []
    assert "8.89 times its floor" in missed_targets([cost], "tuned", 5.0)[0]
    assert missed_targets([cost], "before", 5.0) == []  # only the judged variant


def test_the_command_fails_when_the_target_is_missed(tmp_path, capsys):
    run = fake_run(tmp_path / "run")
    out = tmp_path / "step_cost.csv"
    assert main(["step-cost", f"default:tuned={run}", "--judged", "tuned", "--target", "10",
                 "-o", str(out)]) == 0
    with open(out, newline="") as f:
        rows = list(csv.DictReader(f))
    assert rows[0]["variant"] == "tuned" and float(rows[0]["floor_s"]) == pytest.approx(0.045)
    assert main(["step-cost", f"default:tuned={run}", "--judged", "tuned", "--target", "5",
                 "-o", str(out)]) == 4
    assert "target missed: default" in capsys.readouterr().out


def test_a_newton_regression_misses_its_recorded_counts_though_the_ratio_improves(tmp_path, capsys):
    """Twice the Newton iterations per step at the same wall time double the floor and halve
    the ratio: the ratio target passes, the recorded counts catch it."""
    good = step_cost(fake_run(tmp_path / "good"), tmp_path / "good" / "solve.log", "default", "tuned")
    slow = fake_run(tmp_path / "slow", newton=(8, 4))
    bad = step_cost(slow, slow / "solve.log", "default", "tuned")
    assert bad.ratio_to_floor == pytest.approx(good.ratio_to_floor / 2)
    recorded = {"default": {"newton_per_step": 3.0, "jacobians_per_step": 0.5}}
    assert missed_counts([good], "tuned", recorded, 0.1) == []
    missed = missed_counts([bad], "tuned", recorded, 0.1)
    assert len(missed) == 1 and "6 newton per step, recorded 3" in missed[0]
    assert missed_counts([bad], "before", recorded, 0.1) == []  # only the judged variant
    assert "no recorded" in missed_counts([good], "tuned", {"paper": recorded["default"]}, 0.1)[0]
    out = str(tmp_path / "x.csv")
    assert main(["step-cost", f"default:tuned={slow}", "--judged", "tuned", "--target", "10",
                 "--recorded", "default=3,0.5", "-o", out]) == 4
    assert "target missed: default: 6 newton per step" in capsys.readouterr().out
    assert main(["step-cost", f"default:tuned={slow}", "--judged", "tuned", "--target", "10",
                 "--recorded", "default=6,0.5", "-o", out]) == 0


def test_a_run_without_its_timing_or_with_a_part_missing_is_refused(tmp_path):
    run = fake_run(tmp_path / "run", timing="assembly:residual 8 0.08\n")
    with pytest.raises(SolverOutputError, match="linear:back-substitution"):
        step_cost(run, run / "solve.log", "default", "tuned")
    (run / "timing.txt").unlink()
    with pytest.raises(SolverOutputError, match="timing.txt: missing"):
        step_cost(run, run / "solve.log", "default", "tuned")
    assert main(["step-cost", f"default={run}", "--judged", "tuned", "--target", "2",
                 "-o", str(tmp_path / "x.csv")]) == 2


TINY_STEP_COST = """
step_cost:
  base: tiny
  resolutions: {coarse: 0, fine: 1}
  variants:
    before:
      Linear solver/Reuse analysis: false
      Linear solver/BLAS threads: 0
    tuned: {}
  judged: tuned
  target: 1000.0
"""


def test_tiny_step_cost_study(tmp_path):
    """Two resolutions, two variants: a row for each run with its parts and floor, and the
    variants' runs equal in every number but wall time."""
    workdir = make_workdir(tmp_path)
    config = workdir / "config" / "config.yaml"
    config.write_text(config.read_text() + TINY_STEP_COST)
    run = snakemake(workdir, "--cores", "2", "step_cost")
    assert run.returncode == 0, run.output
    results = workdir / "results" / "step_cost"
    with open(results / "step_cost.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert {(r["resolution"], r["variant"]) for r in rows} == {
        ("coarse", "before"), ("coarse", "tuned"), ("fine", "before"), ("fine", "tuned")}
    dofs = {r["resolution"]: int(r["dofs"]) for r in rows}
    assert dofs["fine"] > 3 * dofs["coarse"]
    for r in rows:
        assert int(r["steps"]) == 3
        assert 0 < float(r["floor_s"]) < float(r["step_wall_s"])
    assert "x floor" in run.output
    # The same Newton iterations and Jacobians, and the same state to the printed digits
    # (10): only the final residual, at the round-off floor, may differ, because threaded
    # BLAS sums the dense blocks in another order.
    for resolution in ("coarse", "fine"):
        columns, before = read_table(results / resolution / "before" / "statistics.txt")
        _, tuned = read_table(results / resolution / "tuned" / "statistics.txt")
        same = [k for k, c in enumerate(columns) if c.name not in ("wall_time", "residual_l2")]
        assert before[:, same] == pytest.approx(tuned[:, same], rel=1e-9, abs=1e-14), resolution


@pytest.mark.parametrize("change, entry", [
    ("judged: tuned", "step_cost.judged"),
    ("Linear solver/BLAS threads", "step_cost"),
])
def test_a_bad_step_cost_config_is_refused(tmp_path, change, entry):
    workdir = make_workdir(tmp_path)
    config = workdir / "config" / "config.yaml"
    wrong = {"judged: tuned": "judged: fastest",
             "Linear solver/BLAS threads": "BLAS threads"}[change]
    config.write_text(config.read_text() + TINY_STEP_COST.replace(change, wrong))
    run = snakemake(workdir, "-n", "step_cost")
    assert run.returncode != 0 and entry in run.output, run.output
