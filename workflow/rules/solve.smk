# Solving one case: its parameter file from the case, then the solver.


rule parameters:
    """The solver's parameter file and the provenance of the run; a case the solver side
    cannot run (another geometry, a missing section) is refused when the DAG is built.
    """
    input:
        case=solver_case,
        mesh="results/{case}/mesh.msh",
    output:
        prm="results/{case}/case.prm",
        provenance="results/{case}/provenance.json",
    log:
        "results/{case}/logs/parameters.log",
    params:
        out_dir=lambda wildcards: f"results/{wildcards.case}/solver",
    script:
        "../scripts/solver_parameters.py"


rule solve:
    """How the run ended is the solver's exit code (run_solver.sh). A run that fails stops
    its job (the log says why), except in a sweep: there a run that diverges, inverts the
    mesh or goes non-finite (exit 2, 3, 5) is a result, kept with what it wrote up to its
    last good step, and status.txt says how it ended (newton failed, mesh inverted,
    non-finite, with the solver's message); a point of the stability map that runs past
    stress.time_limit is stopped and ends as 'time limit'. A failed job's outputs are
    deleted, so its table, status (with the exit code), log and last good state are
    copied to results/{case}/failed/ first, removed again when a run ends well. A run
    stopped by SIGTERM or SIGINT (profiles/slurm asks for one ahead of the time limit)
    writes its checkpoint and exits 6: the job fails, and the next run goes on from
    there, as does one that was killed, from its last checkpoint. A case with
    parallel.processes > 1 runs on that many MPI processes of one thread each, started by
    config's mpi_launcher (mpirun here, srun in profiles/slurm)."""
    input:
        prm="results/{case}/case.prm",
        mesh="results/{case}/mesh.msh",
        exe=SOLVER_BUILD_DIR / "aortic_solver",
    output:
        table="results/{case}/solver/statistics.txt",
        parameters="results/{case}/solver/used_parameters.prm",
        status="results/{case}/solver/status.txt",
    log:
        "results/{case}/logs/solve.log",
    threads: lambda wildcards: solve_cores(wildcards.case)
    resources:
        mem_mb=8000,
        runtime=240,
        # An MPI solve is the SLURM executor's MPI job: sbatch --ntasks=tasks with one CPU
        # per task, and no srun around the job, whose shell starts the processes itself
        # (resource mpi, the launcher). A serial solve has no mpi (None drops a resource)
        # and keeps one task with its threads.
        tasks=lambda wildcards: case_processes(wildcards.case),
        mpi=lambda wildcards: mpi_launcher(wildcards.case),
        cpus_per_task=lambda wildcards: (
            1 if case_processes(wildcards.case) > 1 else None
        ),
    params:
        tolerate=lambda wildcards: (
            "yes" if wildcards.case.startswith("sweeps/") else "no"
        ),
        time_limit=lambda wildcards: point_time_limit(wildcards.case),
        script=SCRIPTS / "run_solver.sh",
        # threads per process: the job's for one process, one each for MPI processes
        solver_threads=lambda wildcards, threads: (
            threads if case_processes(wildcards.case) == 1 else 1
        ),
        launcher=lambda wildcards: mpi_launcher(wildcards.case) or "",
    # exec: the script, which waits for the solver to stop on a SIGTERM, is the job's
    # process, not a shell that would die at once
    shell:
        "exec bash {params.script} {input.exe} {input.prm} {input.mesh} {params.solver_threads}"
        " {log} {output.status} {params.tolerate} {params.time_limit} {params.launcher:q}"
