"""What a written mesh holds, read back through meshio: cells per material, boundary
faces per boundary, and the quality figures the CLI prints (smallest cell, worst aspect
ratio, smallest Jacobian)."""

from __future__ import annotations

import contextlib
import io
from pathlib import Path

import meshio
import numpy as np

from .tags import BOUNDARY_NAMES, MATERIAL_NAMES

CELL_TYPE = {2: "quad", 3: "hexahedron"}
FACE_TYPE = {2: "line", 3: "quad"}

# Corners of a gmsh hexahedron (0-3 bottom, counter-clockwise; 4-7 above them), each with
# three neighbours forming a right-handed frame in a well-shaped cell.
_HEX_FRAMES = [(0, 1, 3, 4), (1, 2, 0, 5), (2, 3, 1, 6), (3, 0, 2, 7),
               (4, 7, 5, 0), (5, 4, 6, 1), (6, 5, 7, 2), (7, 6, 4, 3)]
_HEX_EDGES = [(0, 1), (1, 2), (2, 3), (3, 0), (4, 5), (5, 6), (6, 7), (7, 4),
              (0, 4), (1, 5), (2, 6), (3, 7)]


def corner_jacobians(points: np.ndarray, cells: np.ndarray, dim: int) -> np.ndarray:
    """Determinant of the Jacobian of the bilinear/trilinear map at each corner,
    shape (n_cells, corners); positive for a valid, positively oriented cell."""
    x = points[cells][..., :dim]
    if dim == 2:
        nxt, prv = np.roll(x, -1, axis=1), np.roll(x, 1, axis=1)
        a, b = nxt - x, prv - x
        return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    dets = []
    for c, i, j, k in _HEX_FRAMES:
        frame = np.stack([x[:, i] - x[:, c], x[:, j] - x[:, c], x[:, k] - x[:, c]], axis=-1)
        dets.append(np.linalg.det(frame))
    return np.stack(dets, axis=1)


def edge_lengths(points: np.ndarray, cells: np.ndarray, dim: int) -> np.ndarray:
    x = points[cells][..., :dim]
    edges = [(0, 1), (1, 2), (2, 3), (3, 0)] if dim == 2 else _HEX_EDGES
    return np.stack([np.linalg.norm(x[:, b] - x[:, a], axis=-1) for a, b in edges], axis=1)


def cell_sizes(points: np.ndarray, cells: np.ndarray, dim: int) -> np.ndarray:
    """Area (2D, m^2) or volume (3D, m^3) of each cell, for straight-sided cells."""
    if dim == 2:
        x = points[cells][..., :2]
        return 0.5 * np.abs(np.sum(x[..., 0] * np.roll(x[..., 1], -1, axis=1)
                                   - np.roll(x[..., 0], -1, axis=1) * x[..., 1], axis=1))
    # Six tetrahedra around the diagonal 0-6.
    x = points[cells]
    tets = [(0, 1, 2, 6), (0, 2, 3, 6), (0, 3, 7, 6), (0, 7, 4, 6), (0, 4, 5, 6), (0, 5, 1, 6)]
    vol = np.zeros(len(cells))
    for a, b, c, d in tets:
        vol += np.abs(np.linalg.det(np.stack([x[:, b] - x[:, a], x[:, c] - x[:, a],
                                              x[:, d] - x[:, a]], axis=-1))) / 6
    return vol


def summarize(path: str | Path, dim: int) -> dict:
    """Counts per tag and quality figures of the mesh file at ``path``."""
    with contextlib.redirect_stdout(io.StringIO()):  # meshio's gmsh reader prints a blank line
        mesh = meshio.read(path)
    cell_type, face_type = CELL_TYPE[dim], FACE_TYPE[dim]
    tags = mesh.cell_data["gmsh:physical"]
    material_counts: dict[int, int] = {}
    boundary_counts: dict[int, int] = {}
    blocks = []
    other_types = set()
    for block, block_tags in zip(mesh.cells, tags):
        if block.type == cell_type:
            blocks.append(block.data)
            counts = material_counts
        elif block.type == face_type:
            counts = boundary_counts
        else:
            other_types.add(block.type)
            continue
        for tag, n in zip(*np.unique(block_tags, return_counts=True)):
            counts[int(tag)] = counts.get(int(tag), 0) + int(n)
    per_material = {MATERIAL_NAMES.get(t, f"unknown({t})"): n for t, n in sorted(material_counts.items())}
    per_boundary = {BOUNDARY_NAMES.get(t, f"unknown({t})"): n for t, n in sorted(boundary_counts.items())}
    cells = np.concatenate(blocks)
    jac = corner_jacobians(mesh.points, cells, dim)
    edges = edge_lengths(mesh.points, cells, dim)
    sizes = cell_sizes(mesh.points, cells, dim)
    # Scaled Jacobian: the corner determinant over the product of the corner's edge
    # lengths, 1 for a right angle, <= 0 for a folded cell.
    scaled = _scaled_jacobians(mesh.points, cells, dim, jac)
    return {
        "dim": dim,
        "n_cells": int(len(cells)),
        "n_vertices": int(len(mesh.points)),
        "cells_per_material": per_material,
        "faces_per_boundary": per_boundary,
        "other_element_types": sorted(other_types),
        "smallest_cell_size": float(sizes.min()),
        "smallest_cell_size_unit": "m^2" if dim == 2 else "m^3",
        "shortest_edge_m": float(edges.min()),
        "worst_aspect_ratio": float((edges.max(axis=1) / edges.min(axis=1)).max()),
        "smallest_jacobian": float(jac.min()),
        "smallest_jacobian_unit": "m^2" if dim == 2 else "m^3",
        "smallest_scaled_jacobian": float(scaled.min()),
    }


def _scaled_jacobians(points, cells, dim, jac):
    x = points[cells][..., :dim]
    if dim == 2:
        a = np.linalg.norm(np.roll(x, -1, axis=1) - x, axis=-1)
        b = np.linalg.norm(np.roll(x, 1, axis=1) - x, axis=-1)
        return jac / (a * b)
    norms = []
    for c, i, j, k in _HEX_FRAMES:
        norms.append(np.prod([np.linalg.norm(x[:, n] - x[:, c], axis=-1) for n in (i, j, k)],
                             axis=0))
    return jac / np.stack(norms, axis=1)


def format_summary(summary: dict) -> str:
    lines = [f"{summary['n_cells']} cells, {summary['n_vertices']} vertices ({summary['dim']}D)",
             "cells per material:"]
    lines += [f"  {name:<22} {n}" for name, n in summary["cells_per_material"].items()]
    lines.append("faces per boundary:")
    lines += [f"  {name:<22} {n}" for name, n in summary["faces_per_boundary"].items()]
    lines += [
        f"smallest cell:          {summary['smallest_cell_size']:.4g} {summary['smallest_cell_size_unit']}"
        f" (shortest edge {summary['shortest_edge_m']:.4g} m)",
        f"worst aspect ratio:     {summary['worst_aspect_ratio']:.4g}",
        f"smallest Jacobian:      {summary['smallest_jacobian']:.4g} {summary['smallest_jacobian_unit']}"
        f" (scaled: {summary['smallest_scaled_jacobian']:.4g})",
    ]
    return "\n".join(lines)
