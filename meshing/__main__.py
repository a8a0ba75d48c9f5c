"""Command line: mesh one geometry and print its summary.

    python -m meshing channel --config config/meshes/channel.yaml -o results/mesh.msh
    python -m meshing turek-hron --refinement 1 -o th.msh
    python -m meshing channel --show-parameters
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import yaml

from . import GEOMETRIES, MeshConfigError, load_params, write_mesh
from .params import describe
from .quality import format_summary


def _read_config(path: str | None, section: str | None) -> dict:
    if path is None:
        return {}
    try:
        data = yaml.safe_load(Path(path).read_text())
    except FileNotFoundError:
        raise MeshConfigError("--config", f"no such file: {path}") from None
    except yaml.YAMLError as e:
        raise MeshConfigError("--config", f"{path} is not valid YAML: {e}") from None
    data = {} if data is None else data
    if section:
        for key in section.split("."):
            if not isinstance(data, dict) or key not in data:
                raise MeshConfigError(section, f"no such section in {path}")
            data = data[key]
    if not isinstance(data, dict):
        raise MeshConfigError(section or "--config", f"expected a mapping of mesh parameters in {path}")
    return dict(data)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m meshing", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("geometry", choices=sorted(GEOMETRIES))
    parser.add_argument("--config", help="YAML file with the geometry's parameters")
    parser.add_argument("--section", help="dotted key of the parameters inside the YAML file")
    parser.add_argument("--refinement", type=int, help="override the refinement level")
    parser.add_argument("-o", "--output", help="mesh file to write (.msh)")
    parser.add_argument("--json", action="store_true", help="print the summary as JSON")
    parser.add_argument("--show-parameters", action="store_true",
                        help="print the parameters (defaults or as configured) with units, and stop")
    args = parser.parse_args(argv)

    try:
        mapping = _read_config(args.config, args.section)
        if args.refinement is not None:
            mapping["refinement"] = args.refinement
        params = load_params(args.geometry, mapping)
        if args.show_parameters:
            print(describe(params))
            return 0
        if not args.output:
            raise MeshConfigError("--output", "give the mesh file to write with -o")
        if Path(args.output).suffix != ".msh":
            raise MeshConfigError("--output", f"must end in .msh, got {args.output}")
    except MeshConfigError as e:
        print(f"meshing: error: {e}", file=sys.stderr)
        return 2

    info = write_mesh(args.geometry, params, args.output)
    if args.json:
        print(json.dumps(info["summary"], indent=2))
    else:
        print(f"{args.geometry} mesh written to {args.output} (sidecar {Path(args.output).with_suffix('.json')})")
        print(format_summary(info["summary"]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
