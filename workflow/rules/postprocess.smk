# From a case's solver output to its netCDF time series and figures.


rule timeseries:
    input:
        table="results/{case}/solver/statistics.txt",
    output:
        "results/{case}/timeseries.nc",
    log:
        "results/{case}/logs/timeseries.log",
    params:
        folder=lambda wildcards: f"results/{wildcards.case}/solver",
    shell:
        "python -m postprocess case {params.folder} -o {output} > {log} 2>&1"


rule summary:
    """How the run went (steps, wall time, Newton work, cuts, min det F, false lumen)."""
    input:
        "results/{case}/timeseries.nc",
    output:
        "results/{case}/summary.txt",
    log:
        "results/{case}/logs/summary.log",
    shell:
        "python -m postprocess summary {input} > {output} 2> {log}"


rule timeseries_figure:
    input:
        "results/{case}/timeseries.nc",
    output:
        png="results/{case}/figures/timeseries.png",
        pdf="results/{case}/figures/timeseries.pdf",
    log:
        "results/{case}/logs/timeseries_figure.log",
    shell:
        "python -m postprocess figures timeseries {input} -o results/{wildcards.case}/figures/timeseries"
        " > {log} 2>&1"


rule front_figure:
    """The tear's front of a case whose rupture has criteria: its position, the torn
    length, its speed and how close the intact cells are to failing, over time."""
    input:
        "results/{case}/timeseries.nc",
    output:
        png="results/{case}/figures/front.png",
        pdf="results/{case}/figures/front.pdf",
    log:
        "results/{case}/logs/front_figure.log",
    shell:
        "python -m postprocess figures front {input} -o results/{wildcards.case}/figures/front"
        " > {log} 2>&1"


rule slices_figure:
    """A 3D case (the tube) at its last snapshot: the longitudinal section by velocity,
    a cross-section by pressure and the wall's surface by displacement."""
    input:
        table="results/{case}/solver/statistics.txt",
    output:
        png="results/{case}/figures/slices.png",
        pdf="results/{case}/figures/slices.pdf",
    log:
        "results/{case}/logs/slices_figure.log",
    shell:
        "python -m postprocess figures slices results/{wildcards.case}/solver"
        " -o results/{wildcards.case}/figures/slices > {log} 2>&1"


rule paper_figures:
    """The paper's Fig. 1 (pressure) and Fig. 2 (pressure and velocity magnitude on the
    deformed domain) at the times config/config.yaml gives under paper.figure_times."""
    input:
        table="results/{case}/solver/statistics.txt",
    output:
        expand(
            "results/{{case}}/figures/{name}.{ext}",
            name=["fig1_pressure", "fig2_pressure_velocity_deformed"],
            ext=["png", "pdf"],
        ),
    log:
        "results/{case}/logs/paper_figures.log",
    params:
        times=lambda wildcards: config["paper"]["figure_times"],
    shell:
        "python -m postprocess figures paper results/{wildcards.case}/solver"
        " --out results/{wildcards.case}/figures"
        " --fig1-time {params.times[0]} --fig2-time {params.times[1]} > {log} 2>&1"


rule sweep_dataset:
    """All points of a sweep in one dataset; points that ended early are NaN after their
    end and carry their status."""
    input:
        lambda wildcards: [
            f"results/{case}/solver/status.txt" for case in SWEEPS[wildcards.sweep]
        ],
    output:
        nc="results/sweeps/{sweep}/sweep.nc",
        manifest="results/sweeps/{sweep}/sweep.yaml",
    log:
        "results/sweeps/{sweep}/logs/sweep.log",
    params:
        parameters=lambda wildcards: swept_parameters(wildcards.sweep),
        cases=lambda wildcards: [
            {
                "folder": f"results/{case}/solver",
                "values": {k.split(".")[-1]: v for k, v in values.items()},
            }
            for case, (_, values) in SWEEPS[wildcards.sweep].items()
        ],
    script:
        "../scripts/sweep_dataset.py"


rule sweep_figure:
    input:
        "results/sweeps/{sweep}/sweep.nc",
    output:
        png="results/sweeps/{sweep}/figures/{quantity}.png",
        pdf="results/sweeps/{sweep}/figures/{quantity}.pdf",
    log:
        "results/sweeps/{sweep}/logs/figure_{quantity}.log",
    params:
        options=lambda wildcards: sweep_figure_options(
            sweep_figures(wildcards.sweep)[wildcards.quantity]
        ),
    shell:
        "python -m postprocess figures sweep {input} {params.options}"
        " -o results/sweeps/{wildcards.sweep}/figures/{wildcards.quantity} > {log} 2>&1"


rule stress_map:
    """A stability study (config's stress or stress_physiological): every map's points by
    how they ended (finished, newton failed, non-finite, mesh inverted, time limit), in
    one dataset and one figure per map, in results/<study>/."""
    input:
        lambda wildcards: [
            f"results/sweeps/{sweep}/sweep.nc"
            for sweep in STRESS_MAPS[wildcards.study].values()
        ],
    output:
        nc="results/{study}/stress.nc",
        figures=directory("results/{study}/figures"),
    log:
        "results/{study}/logs/stress.log",
    wildcard_constraints:
        study="|".join(STRESS_STUDIES) or "stress",
    params:
        maps=lambda wildcards: " ".join(
            f"{name}=results/sweeps/{sweep}/sweep.nc"
            for name, sweep in STRESS_MAPS[wildcards.study].items()
        ),
        must_finish=lambda wildcards: " ".join(
            f"'{name}:{entry}>={least:g}'"
            for name, stress_map in STRESS_STUDIES[wildcards.study]["maps"].items()
            for entry, least in stress_map.get("must_finish", {}).items()
        ),
    shell:
        # Snakemake's bash has pipefail: the exit status (4: a point that must finish did
        # not) stands
        "python -m postprocess stress {params.maps} --must-finish {params.must_finish}"
        " -o results/{wildcards.study} 2>&1 | tee {log}"


rule convergence:
    """The convergence study: observed orders in space and time, Richardson estimates.

    config's convergence: every quantity's observed orders in space and time, Richardson
    estimates of each run's error, the work-precision figure, in results/convergence/.
    Duration: about 1.5 h on 2 cores (5 runs: the one on level 2 about 50 min, measured;
    the others estimated from the paper's level-1 run, 566 s).
    """
    input:
        "results/sweeps/convergence/sweep.nc",
    output:
        table="results/convergence/convergence.csv",
        figure="results/convergence/work_precision.png",
    log:
        "results/convergence/logs/convergence.log",
    params:
        times=lambda wildcards: " ".join(f"{t:g}" for t in CONVERGENCE["times"]),
        space_step=lambda wildcards: repr(CONVERGENCE["space"]["time_step"]),
        time_level=lambda wildcards: CONVERGENCE["time"]["refinement"],
        probes=lambda wildcards: " ".join(
            f"--{k.replace('_', '-')}-probe {v}"
            for k, v in CONVERGENCE["probes"].items()
        ),
    shell:
        "python -m postprocess convergence {input} --times {params.times} {params.probes}"
        " --space-time-step {params.space_step} --time-refinement {params.time_level}"
        " -o results/convergence > {log} 2>&1 && cat {log}"


rule cycles:
    """A pulsatile case cycle by cycle (its inflow.waveform and output.probe_roles):
    pressures in both lumens and at the outlets, the flap's motion (along
    output.flap_normal where the case gives it), the flow split, each of
    output.probe_sections' flap motion, flap movement index and TL - FL difference (along
    the section's own normal where it has one), and the change from one cycle to the
    next, as CSV, printed and as a figure."""
    input:
        "results/{case}/timeseries.nc",
    output:
        table="results/{case}/cycles.csv",
        figure="results/{case}/figures/cycles.png",
    log:
        "results/{case}/logs/cycles.log",
    params:
        period=lambda wildcards: cycles_of(wildcards.case)[0],
        roles=lambda wildcards: cycles_of(wildcards.case)[1],
        # --flap-normal NX,NY,NZ and a --section per output.probe_sections, :NX,NY,NZ
        # after it where the section has a normal of its own ("" without)
        flap=lambda wildcards: cycles_options(wildcards.case),
    shell:
        "python -m postprocess cycles {input} --period {params.period}"
        " --flap-probe {params.roles[flap]} --true-lumen-probe {params.roles[true_lumen]}"
        " --false-lumen-probe {params.roles[false_lumen]} {params.flap} -o {output.table}"
        " --figure results/{wildcards.case}/figures/cycles > {log} 2>&1"


rule flap_figure:
    """A 3D case's flap (a septum, its output.flap_normal) at the snapshot of its first
    output time: the flap's cells on the deformed configuration, coloured by the
    displacement along the normal, its largest value in the title."""
    input:
        table="results/{case}/solver/statistics.txt",
    output:
        png="results/{case}/figures/flap.png",
        pdf="results/{case}/figures/flap.pdf",
    log:
        "results/{case}/logs/flap_figure.log",
    params:
        # --time T [s], the time step the first output time's snapshot is written at, and
        # --normal NX,NY,NZ [1]
        options=lambda wildcards: flap_figure_options(wildcards.case),
    shell:
        "python -m postprocess figures flap results/{wildcards.case}/solver"
        " {params.options} -o results/{wildcards.case}/figures/flap > {log} 2>&1"


rule tbad_comparison:
    """The 3D type B dissection cases against published measurements, a table.

    The four tbad cases (dissection_tbad_acute, _chronic, _acute_small_entry and
    _acute_small_exit) at the last cycle all of them have, at probe section 1 (z = 45 mm,
    between the tears): the flap movement index against Minami et al. 1999, the TL - FL
    pressure difference and the false lumen's flow against Zimmermann et al. 2023, the
    false lumen's share of the outflow against Clough et al. 2012, each with its goal and
    verdict (config/measurements/type_b_dissection.yaml), in
    results/tbad_comparison/comparison.csv and printed as a Markdown table. A missed goal
    is a verdict in the table, not a failed job; a cycle table the comparison cannot read
    fails it.
    Duration: about 2.5 h on 2 cores, the four cases' two cycles each (the acute case's
    took 37 min); the comparison itself about a second.
    """
    input:
        acute="results/dissection_tbad_acute/cycles.csv",
        chronic="results/dissection_tbad_chronic/cycles.csv",
        small_entry="results/dissection_tbad_acute_small_entry/cycles.csv",
        small_exit="results/dissection_tbad_acute_small_exit/cycles.csv",
        measurements="config/measurements/type_b_dissection.yaml",
    output:
        "results/tbad_comparison/comparison.csv",
    log:
        "results/tbad_comparison/logs/comparison.log",
    shell:
        # Snakemake's bash has pipefail: the command's exit status stands; 1 (a goal
        # missed, the table written) is the result, 2 (bad input) fails the job. The CSV
        # is written last, so a job that fails on the way has no output.
        "python -m postprocess compare-tbad --acute {input.acute} --chronic {input.chronic}"
        " --small-entry {input.small_entry} --small-exit {input.small_exit}"
        " --measurements {input.measurements} -o {output} 2>&1 | tee {log}"
        " || [ $? -eq 1 ]"
