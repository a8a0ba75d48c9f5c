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
