// Reading the meshes that meshing/ writes, and describing them by the shared tag table.
#pragma once

#include <deal.II/base/types.h>
#include <deal.II/grid/tria.h>

#include <map>
#include <stdexcept>
#include <string>
#include <utility>

namespace aortic
{
  /** An error in a user's mesh file (missing, binary, untagged, unreadable): a plain message,
   *  no stack trace; the programs exit with 1 (bad input) on it. */
  class MeshError : public std::runtime_error
  {
  public:
    using std::runtime_error::runtime_error;
  };

  /**
   * Spatial dimension of an ASCII Gmsh file (MSH 4.1 or 2.2): 3 if it holds hexahedra,
   * tetrahedra, prisms or pyramids, else 2. Throws if the file cannot be read or is
   * binary (deal.II's reader takes ASCII only).
   */
  int
  mesh_dimension(const std::string &msh_file);

  /**
   * Read an ASCII Gmsh file into @p tria: physical surface (2D) / volume (3D) tags become
   * material ids, physical curve (2D) / surface (3D) tags boundary ids. Fails with a
   * message naming the file if it is missing, not a mesh, or has cells or boundary faces
   * that no physical group tags.
   */
  template <int dim>
  void
  read_mesh(const std::string &msh_file, dealii::Triangulation<dim> &tria);

  /**
   * The active cells of @p refined as the coarse cells of @p flat (empty, such as a
   * parallel::distributed triangulation), in the same order, with their material ids and
   * the boundary ids of their boundary faces: a refined mesh whose cells all exist on every
   * process. Manifold ids are not copied (they are set from the geometry).
   */
  template <int dim>
  void
  flatten_mesh(const dealii::Triangulation<dim> &refined, dealii::Triangulation<dim> &flat);

  /** How many cells, boundary faces and interface faces carry each tag. */
  struct MeshCensus
  {
    unsigned int                                   n_cells = 0;
    std::map<dealii::types::material_id, unsigned> cells_per_material;
    std::map<dealii::types::boundary_id, unsigned> faces_per_boundary;
    /** Interior faces between cells of two different materials, keyed (lower, higher). */
    std::map<std::pair<dealii::types::material_id, dealii::types::material_id>, unsigned>
      faces_per_interface;
  };

  template <int dim>
  MeshCensus
  take_census(const dealii::Triangulation<dim> &tria);

  /** Name of a tag in the tag table, or "untagged" / "unknown(<id>)". */
  std::string
  material_name(dealii::types::material_id id);
  std::string
  boundary_name(dealii::types::boundary_id id);
} // namespace aortic
