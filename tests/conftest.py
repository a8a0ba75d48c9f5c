"""Shared fixtures: where things are, and meshes written once per test session."""

from __future__ import annotations

import json
import os
from pathlib import Path

import meshio
import numpy as np
import pytest

from meshing import load_params, write_mesh

ROOT = Path(__file__).resolve().parents[1]
BUILD_DIR = Path(os.environ.get("AORTIC_BUILD_DIR", ROOT / "build" / "solver"))
# The published benchmark values, kept in the repository with their citation.
TUREK_HRON_CASES = ROOT / "solver" / "cases" / "turek_hron"

# The meshes every mesh test looks at: each geometry with default parameters, and the
# channel with an entry tear (the variant that adds the entry_tear material).
MESH_CASES = {
    "channel": ("channel", {}),
    "channel_tear": ("channel", {"entry_tear": {"x_start": 0.02, "x_end": 0.0225}}),
    "turek-hron": ("turek-hron", {}),
    "tube": ("tube", {}),
}


@pytest.fixture(scope="session")
def turek_hron_reference() -> dict:
    return json.loads((TUREK_HRON_CASES / "turek_hron_2006.json").read_text())


@pytest.fixture(scope="session")
def mesh_info_exe() -> Path:
    exe = BUILD_DIR / "mesh_info"
    assert exe.is_file(), f"{exe} is missing: build the solver first (make setup)"
    return exe


class WrittenMesh:
    """A mesh written by meshing/, read back with meshio."""

    def __init__(self, geometry: str, overrides: dict, path: Path):
        self.geometry = geometry
        self.params = load_params(geometry, overrides)
        self.path = path
        self.info = write_mesh(geometry, self.params, path)
        self.dim = self.info["dim"]
        self.mesh = meshio.read(path)
        cell_type = "quad" if self.dim == 2 else "hexahedron"
        face_type = "line" if self.dim == 2 else "quad"
        self.cells, self.cell_tags = self._blocks(cell_type)
        self.faces, self.face_tags = self._blocks(face_type)
        self.element_types = {b.type for b in self.mesh.cells}

    def _blocks(self, cell_type):
        data, tags = [], []
        for block, block_tags in zip(self.mesh.cells, self.mesh.cell_data["gmsh:physical"]):
            if block.type == cell_type:
                data.append(block.data)
                tags.append(block_tags)
        if not data:
            return np.zeros((0, 0), dtype=int), np.zeros(0, dtype=int)
        return np.concatenate(data), np.concatenate(tags)

    @property
    def points(self) -> np.ndarray:
        return self.mesh.points

    def cell_faces(self) -> np.ndarray:
        """Vertex sets of each cell's faces, shape (n_cells, faces, vertices per face)."""
        if self.dim == 2:
            local = [(0, 1), (1, 2), (2, 3), (3, 0)]
        else:
            local = [(0, 1, 2, 3), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6),
                     (3, 0, 4, 7)]
        return np.stack([self.cells[:, list(f)] for f in local], axis=1)


@pytest.fixture(scope="session")
def meshes(tmp_path_factory) -> dict[str, WrittenMesh]:
    out = tmp_path_factory.mktemp("meshes")
    return {name: WrittenMesh(g, o, out / f"{name}.msh") for name, (g, o) in MESH_CASES.items()}


@pytest.fixture(scope="session")
def refined_meshes(tmp_path_factory) -> dict[str, WrittenMesh]:
    """The same geometries one refinement level up."""
    out = tmp_path_factory.mktemp("refined")
    return {name: WrittenMesh(g, {**o, "refinement": 1}, out / f"{name}.msh")
            for name, (g, o) in MESH_CASES.items()}
