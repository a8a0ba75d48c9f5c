# Meshing: one Gmsh run per case, from the case file's mesh section.


rule mesh:
    input:
        case="config/cases/{case}.yaml",
    output:
        mesh="results/{case}/mesh.msh",
        sidecar="results/{case}/mesh.json",
    log:
        "results/{case}/logs/mesh.log",
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    params:
        geometry=lambda wildcards: CASES[wildcards.case]["geometry"],
    shell:
        "python -m meshing {params.geometry} --config {input.case} --section mesh"
        " -o {output.mesh} > {log} 2>&1"


rule mesh_census:
    """What the solver's deal.II reader sees in the mesh: cells per material id, faces per
    boundary id and per material interface."""
    input:
        mesh="results/{case}/mesh.msh",
        exe=SOLVER_BUILD_DIR / "mesh_info",
    output:
        "results/{case}/mesh_census.txt",
    log:
        "results/{case}/logs/mesh_census.log",
    shell:
        "{input.exe} {input.mesh} > {output} 2> {log}"
