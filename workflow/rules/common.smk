# Validation of the configuration and the case files, before any job starts, and the
# helpers the rules share.

import yaml
from pathlib import Path

from snakemake.utils import validate

from meshing import MeshConfigError, load_params

validate(config, schema="../schemas/config.schema.yaml")

CASE_DIR = Path("config/cases")
# The solver's programs, as the setup (make setup) builds them.
SOLVER_BUILD_DIR = Path("build/solver")


def load_case(case):
    """A case file of config/cases/, its mesh section checked by meshing/'s strict
    parser, so that a bad entry fails here, naming it, and not in a job."""
    path = CASE_DIR / f"{case}.yaml"
    if not path.is_file():
        raise ValueError(f"case {case!r}: no case file {path}")
    data = yaml.safe_load(path.read_text()) or {}
    validate(data, schema="../schemas/case.schema.yaml")
    try:
        load_params(data["geometry"], data.get("mesh"))
    except MeshConfigError as e:
        raise ValueError(f"{path}: mesh.{str(e).split('.', 1)[1]}") from None
    return data


CASES = {path.stem: load_case(path.stem) for path in sorted(CASE_DIR.glob("*.yaml"))}
if config["default_case"] not in CASES:
    raise ValueError(
        f"default_case: no case {config['default_case']!r} in {CASE_DIR} "
        f"(there are: {', '.join(CASES)})"
    )


def case_outputs(case):
    """What a finished case consists of (grows with the pipeline's stages)."""
    return [f"results/{case}/mesh.msh", f"results/{case}/mesh_census.txt"]
