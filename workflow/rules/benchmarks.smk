# The solver's verification benchmarks as workflow jobs: one job per Turek-Hron case and
# mesh level, the table of all of them, the manufactured-solution convergence tables, and
# the work-precision figure.


rule benchmark_mesh:
    output:
        "results/benchmarks/meshes/turek_hron_level{level}.msh",
    log:
        "results/benchmarks/logs/mesh_level{level}.log",
    shell:
        "python -m meshing turek-hron --refinement {wildcards.level} -o {output} > {log} 2>&1"


rule benchmark_run:
    """One Turek-Hron case on one mesh, compared with the published values."""
    input:
        mesh="results/benchmarks/meshes/turek_hron_level{level}.msh",
        case=str(SOLVER_CASES / "{case}.prm"),
        exe=SOLVER_BUILD_DIR / "aortic_turek_hron_bench",
        resume_flag=SCRIPTS / "resume_flag.sh",
    output:
        "results/benchmarks/runs/{case}_level{level}.csv",
    log:
        "results/benchmarks/logs/{case}_level{level}.log",
    wildcard_constraints:
        level=r"\d+",
    threads: 2
    resources:
        mem_mb=8000,
        # [min] Levels 0 and 1 take at most about 2 h here (FSI3 on level 1); each further
        # level has four times the DoFs and costs a transient run at least four times more.
        runtime=lambda wildcards: 720 * 4 ** max(0, int(wildcards.level) - 1),
    params:
        case_dir=SOLVER_CASES,
        work_dir="results/benchmarks/runs/{case}_level{level}",
    # A job run again after an interruption (a cluster's time limit) goes on from the
    # checkpoint of its transient case, if the program, case and mesh are the same. Exit 4
    # (a target missed, the table written) is a result: the `benchmarks` target judges.
    shell:
        "resume=$(bash {input.resume_flag} {params.work_dir}/{wildcards.case}_level{wildcards.level}"
        " --resume {input.exe} {input.case} {input.mesh} 2>> {log}) &&"
        " {input.exe} --cases {wildcards.case} --levels {wildcards.level}"
        " --transient-level {wildcards.level} --mesh-dir results/benchmarks/meshes"
        " --work-dir {params.work_dir} --case-dir {params.case_dir}"
        " --set 'Output/Threads={threads}' $resume --output {output} > {log} 2>&1"
        " || [ $? -eq 4 ]"


rule benchmark_continued:
    """A transient case one level finer than its run, started from the end of that run (its
    periodic state) on its mesh refined once, for benchmarks.continued[case] seconds."""
    input:
        source="results/benchmarks/runs/{case}_level{source}.csv",
        mesh="results/benchmarks/meshes/turek_hron_level{source}.msh",
        case=str(SOLVER_CASES / "{case}.prm"),
        exe=SOLVER_BUILD_DIR / "aortic_turek_hron_bench",
        resume_flag=SCRIPTS / "resume_flag.sh",
    output:
        "results/benchmarks/runs/{case}_level{level}_from{source}.csv",
    log:
        "results/benchmarks/logs/{case}_level{level}_from{source}.log",
    wildcard_constraints:
        level=r"\d+",
        source=r"\d+",
    threads: 2
    resources:
        mem_mb=8000,
        # [min] a few periods, not a whole run: 12 h for level 2, four times more per level above
        runtime=lambda wildcards: 720 * 4 ** max(0, int(wildcards.level) - 2),
    params:
        case_dir=SOLVER_CASES,
        # the source run's work folder: its CSV's name without the suffix
        source_dir=lambda wildcards, input: input.source.removesuffix(".csv"),
        work_dir="results/benchmarks/runs/{case}_level{level}_from{source}",
        refine=lambda wildcards: continued_run(wildcards)[0],
        seconds=lambda wildcards: continued_run(wildcards)[1],
    shell:
        "resume=$(bash {input.resume_flag} {params.work_dir}/{wildcards.case}_level{wildcards.level}"
        " --resume --also 'continue for {params.seconds} s'"
        " {input.exe} {input.case} {input.mesh} {input.source} 2>> {log}) &&"
        " {input.exe} --cases {wildcards.case} --transient-level {wildcards.source}"
        " --refine {params.refine} --continue-from {params.source_dir}"
        " --continue-for {params.seconds} --mesh-dir results/benchmarks/meshes"
        " --work-dir {params.work_dir} --case-dir {params.case_dir}"
        " --set 'Output/Threads={threads}' $resume --output {output} > {log} 2>&1"
        " || [ $? -eq 4 ]"


rule benchmark_table:
    """All runs in one table (the columns of the runs' own), printed too, with each row's
    verdict against its target and, for FSI2 and FSI3, against the refined reference."""
    input:
        runs=benchmark_runs(),
        targets=str(SOLVER_CASES / "targets.json"),
        refined=str(SOLVER_CASES / "featflow_level4.json"),
    output:
        "results/benchmarks/turek_hron.csv",
    log:
        "results/benchmarks/logs/table.log",
    script:
        "../scripts/benchmark_table.py"


rule manufactured_convergence:
    """The manufactured-solution convergence tables the solver's tests print: errors and
    orders in space (steady: Q2/P1 on three meshes) and in time (transient: backward
    Euler, Crank-Nicolson, shifted Crank-Nicolson)."""
    input:
        SOLVER_BUILD_DIR / "tests" / "test_mms_{kind}",
    output:
        "results/benchmarks/manufactured_{kind}.txt",
    log:
        "results/benchmarks/logs/manufactured_{kind}.log",
    wildcard_constraints:
        kind="steady|transient",
    shell:
        "{input} > {output} 2> {log}"


rule work_precision_figure:
    input:
        "results/benchmarks/turek_hron.csv",
    output:
        png="results/benchmarks/figures/work_precision.png",
        pdf="results/benchmarks/figures/work_precision.pdf",
    log:
        "results/benchmarks/logs/work_precision.log",
    shell:
        "python -m postprocess figures work-precision {input}"
        " -o results/benchmarks/figures/work_precision > {log} 2>&1"


rule step_cost_run:
    """One run of the step-cost study: the case at one resolution with one variant's
    solver settings. It takes every core, so that no other job shares the machine while
    it is timed."""
    input:
        prm="results/step_cost/{resolution}/case.prm",
        mesh="results/step_cost/{resolution}/mesh.msh",
        exe=SOLVER_BUILD_DIR / "aortic_solver",
    output:
        table="results/step_cost/{resolution}/{variant}/statistics.txt",
        timing="results/step_cost/{resolution}/{variant}/timing.txt",
    log:
        "results/step_cost/{resolution}/{variant}/solve.log",
    wildcard_constraints:
        resolution=r"[A-Za-z0-9_-]+",
        variant=r"[A-Za-z0-9_-]+",
    threads: workflow.cores
    resources:
        mem_mb=8000,
        runtime=120,
    params:
        settings=step_cost_settings,
        out_dir="results/step_cost/{resolution}/{variant}",
    shell:
        "{input.exe} {input.prm} --set 'Output/Directory={params.out_dir}'"
        " --set 'Output/Threads={threads}' --set 'Output/Write snapshots=false'"
        " --set 'Output/Checkpoint interval=0' {params.settings} > {log} 2>&1"


rule scaling_run:
    """One run of a scaling study: its case at one resolution, on the run's MPI processes
    with the variant's solver settings, from rest or, for a study with a start time, from
    the resolution's spin-up. It takes every core, so that no other job shares the machine
    while it is timed; a run on one process uses both cores' threads."""
    input:
        prm="results/scaling/{study}/{resolution}/case.prm",
        mesh="results/scaling/{study}/{resolution}/mesh.msh",
        exe=SOLVER_BUILD_DIR / "aortic_solver",
        start=scaling_spin_up,
    output:
        table="results/scaling/{study}/{resolution}/{variant}_np{processes}/statistics.txt",
        timing="results/scaling/{study}/{resolution}/{variant}_np{processes}/timing.txt",
        resources="results/scaling/{study}/{resolution}/{variant}_np{processes}/resources.txt",
    log:
        "results/scaling/{study}/{resolution}/{variant}_np{processes}/solve.log",
    wildcard_constraints:
        study=r"[A-Za-z0-9_-]+",
        resolution=r"[A-Za-z0-9_-]+",
        variant=r"[A-Za-z0-9_-]+",
        processes=r"[1-9][0-9]*",
    threads: workflow.cores
    resources:
        mem_mb=20000,
        runtime=600,
        # as a case's solve (solve.smk): on several processes the SLURM executor's MPI job,
        # one task of one CPU per process and the launcher as its mpi; on one, its threads
        tasks=lambda wildcards: int(wildcards.processes),
        mpi=lambda wildcards: scaling_command(wildcards)[0] or None,
        cpus_per_task=lambda wildcards: 1 if int(wildcards.processes) > 1 else None,
    params:
        command=scaling_command,
        out_dir="results/scaling/{study}/{resolution}/{variant}_np{processes}",
    shell:
        "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1"
        " {params.command[0]} {input.exe} {input.prm} --set 'Output/Directory={params.out_dir}'"
        " --set 'Output/Threads={params.command[2]}' --set 'Output/Write snapshots=false'"
        " --set 'Output/Checkpoint interval=0' {params.command[1]} > {log} 2>&1"


rule scaling_spin_up:
    """A scaling study's case at one resolution from rest to the study's start time (with
    the case's own solver), its checkpoint there the state the study's runs start from.
    """
    input:
        prm="results/scaling/{study}/{resolution}/case.prm",
        mesh="results/scaling/{study}/{resolution}/mesh.msh",
        exe=SOLVER_BUILD_DIR / "aortic_solver",
    output:
        checkpoint="results/scaling/{study}/{resolution}/spin_up/checkpoint.bin",
        table="results/scaling/{study}/{resolution}/spin_up/statistics.txt",
    log:
        "results/scaling/{study}/{resolution}/spin_up/solve.log",
    wildcard_constraints:
        study=r"[A-Za-z0-9_-]+",
        resolution=r"[A-Za-z0-9_-]+",
    threads: workflow.cores
    resources:
        mem_mb=20000,
        runtime=600,
    params:
        end=lambda wildcards: SCALING["studies"][wildcards.study]["start"],
        steps=scaling_spin_up_steps,
        out_dir="results/scaling/{study}/{resolution}/spin_up",
    shell:
        "{input.exe} {input.prm} --set 'Output/Directory={params.out_dir}'"
        " --set 'Time/End time={params.end}' --set 'Output/Threads={threads}'"
        " --set 'Output/Write snapshots=false'"
        " --set 'Output/Checkpoint interval={params.steps}' > {log} 2>&1"
