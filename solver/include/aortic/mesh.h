// Reading the meshes that meshing/ writes, and describing them by the shared tag table.
#pragma once

#include <deal.II/base/point.h>
#include <deal.II/base/types.h>
#include <deal.II/grid/manifold.h>
#include <deal.II/grid/tria.h>
#include <deal.II/grid/tria_accessor.h>
#include <deal.II/grid/tria_iterator.h>

#include <cstdint>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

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
   * the boundary ids of their boundary faces: the mesh as read becomes p4est's coarse mesh
   * so. Manifold ids are not copied (they are set from the geometry).
   */
  template <int dim>
  void
  flatten_mesh(const dealii::Triangulation<dim> &refined, dealii::Triangulation<dim> &flat);

  /**
   * A cell's place in an order of the cells that does not depend on how they are
   * distributed over processes: its coarse cell's index, then its child numbers from the
   * coarse cell down, as digits in base 2^dim. On a globally refined mesh (every active
   * cell on one level) the active cells' places are 0 .. n - 1, in the order of the same
   * mesh's active cells refined serially; on a mesh without refinement, the cell's index.
   */
  template <int dim>
  std::uint64_t
  canonical_cell_index(const dealii::CellAccessor<dim, dim> &cell)
  {
    typename dealii::Triangulation<dim>::cell_iterator c(&cell.get_triangulation(),
                                                         cell.level(), cell.index());
    std::vector<unsigned int> path; // child numbers, from the cell up
    while (c->level() > 0)
      {
        const auto parent = c->parent();
        path.push_back(parent->child_iterator_to_index(c));
        c = parent;
      }
    std::uint64_t index = c->index();
    for (auto child = path.rbegin(); child != path.rend(); ++child)
      index = index * dealii::GeometryInfo<dim>::max_children_per_cell + *child;
    return index;
  }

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

  /**
   * A tube whose axis is an arc: the chart (w, theta, psi) of a point at the distance w [m]
   * from the arc, at the angle theta about it and at the angle psi [rad] along it. The
   * arc, of radius |start - center|, lies about @p center in the plane of the direction
   * from @p center to @p start (psi = 0 there) and of @p tangent (the axis's direction
   * at @p start, psi growing along it); theta = 0 points away from the centre. New points
   * between points of one cell are placed at the mean of their charts: on tubes about the
   * arc, and on the arc's planes of constant psi.
   */
  class BentTubeManifold : public dealii::ChartManifold<3, 3, 3>
  {
  public:
    BentTubeManifold(const dealii::Point<3> &center, const dealii::Point<3> &start,
                     const dealii::Tensor<1, 3> &tangent);

    std::unique_ptr<dealii::Manifold<3, 3>>
    clone() const override;

    dealii::Point<3>
    pull_back(const dealii::Point<3> &x) const override;

    dealii::Point<3>
    push_forward(const dealii::Point<3> &chart) const override;

    dealii::DerivativeForm<1, 3, 3>
    push_forward_gradient(const dealii::Point<3> &chart) const override;

    /** The distance [m] of @p x from the arc (the tube's radius through it). */
    double
    distance_from_axis(const dealii::Point<3> &x) const;

  private:
    const dealii::Point<3>     center;
    const double               radius; // the arc's [m]
    dealii::Tensor<1, 3>       e1, e2, e3; // toward start, along the tangent, their normal
  };

  /**
   * The manifolds of a tube (meshing/'s tube and tbad): every cell with all vertices at
   * least @p radius [m] from the axis (the wall) follows tubes about the axis, and so do
   * the faces at that distance (the lumen's surface). The axis runs through @p point along
   * @p axis; with @p bend_center (3 coordinates, else empty) it is the arc about that
   * centre that starts there (BentTubeManifold), and every other cell follows the
   * cylinders about the arc's own axis (through the centre, normal to its plane), the
   * straight mesh's flat cells bent alike. The wall's manifold id is 2, the others' 3.
   * Returns the number of the wall's cells (none: the radius is not the lumen's).
   */
  unsigned int
  attach_tube_manifolds(dealii::Triangulation<3> &tria, const dealii::Tensor<1, 3> &axis,
                        const dealii::Point<3> &point, double radius,
                        const std::vector<double> &bend_center);

  /** Name of a tag in the tag table, or "untagged" / "unknown(<id>)". */
  std::string
  material_name(dealii::types::material_id id);
  std::string
  boundary_name(dealii::types::boundary_id id);
} // namespace aortic
