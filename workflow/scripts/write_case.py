"""Write the case a job runs (rule case_file), exactly as the workflow validated it."""

from pathlib import Path

import yaml

from meshing import require_finite

snakemake = globals()["snakemake"]
# The workflow has validated the case already; this keeps a NaN or an infinity out of the
# case file as run even if a case reached this job another way (no file is written then).
require_finite(snakemake.params.case)
Path(snakemake.output[0]).write_text(
    "# The case as run (SI units), written by the workflow from config/.\n"
    + yaml.safe_dump(snakemake.params.case, sort_keys=False))
Path(snakemake.log[0]).write_text(f"{snakemake.output[0]} written\n")
