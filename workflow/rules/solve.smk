# Solving one case: its parameter file from the case file, then the solver.


rule parameters:
    input:
        case="config/cases/{case}.yaml",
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
    input:
        prm="results/{case}/case.prm",
        mesh="results/{case}/mesh.msh",
        exe=SOLVER_BUILD_DIR / "aortic_solver",
    output:
        table="results/{case}/solver/statistics.txt",
        parameters="results/{case}/solver/used_parameters.prm",
    log:
        "results/{case}/logs/solve.log",
    threads: 2
    resources:
        mem_mb=8000,
        runtime=240,
    shell:
        "{input.exe} {input.prm} --set 'Output/Threads={threads}' > {log} 2>&1"
