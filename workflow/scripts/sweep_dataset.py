"""Rule sweep_dataset: the sweep's manifest (what was run, with which values), its
dataset, and a summary of how each point ended, in the log and on the terminal."""

import sys
from pathlib import Path

import xarray as xr
import yaml

from postprocess.__main__ import main as postprocess

snakemake = globals()["snakemake"]
manifest = {"title": f"Aortic dissection FSI sweep {snakemake.wildcards.sweep}",
            "parameters": snakemake.params.parameters, "cases": snakemake.params.cases}
Path(snakemake.output.manifest).write_text(yaml.safe_dump(manifest, sort_keys=False))
code = postprocess(["sweep", snakemake.output.manifest, "-o", snakemake.output.nc])
if code:
    sys.exit(code)

ds = xr.open_dataset(snakemake.output.nc)
names = [p["name"] for p in snakemake.params.parameters]
lines = []
for case in snakemake.params.cases:
    row = ds.sel(**case["values"])
    where = ", ".join(f"{n} = {case['values'][n]:g}" for n in names)
    status = str(row.status.values)
    note = "" if status == "finished" else f"  (see {Path(case['folder']).parent}/logs/solve.log)"
    lines.append(f"{where}: {status}, end time {float(row.end_time):g} s{note}")
summary = f"sweep {snakemake.wildcards.sweep}:\n" + "\n".join("  " + line for line in lines) + "\n"
Path(snakemake.log[0]).write_text(summary)
sys.stderr.write(summary)
