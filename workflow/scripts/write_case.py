"""Write the case a job runs (rule case_file), exactly as the workflow validated it."""

from pathlib import Path

import yaml

snakemake = globals()["snakemake"]
Path(snakemake.output[0]).write_text(
    "# The case as run (SI units), written by the workflow from config/.\n"
    + yaml.safe_dump(snakemake.params.case, sort_keys=False))
Path(snakemake.log[0]).write_text(f"{snakemake.output[0]} written\n")
