#include <aortic/mesh.h>
#include <aortic/tags.h>

#include <deal.II/base/exceptions.h>
#include <deal.II/grid/grid_in.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/grid/manifold_lib.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <stdexcept>
#include <sstream>

namespace aortic
{
  namespace
  {
    template <int dim>
    std::string
    where(const dealii::Point<dim> &p)
    {
      std::ostringstream s;
      s << '(';
      for (unsigned int d = 0; d < dim; ++d)
        s << (d ? ", " : "") << p[d];
      s << ')';
      return s.str();
    }

    // Gmsh element type numbers of the 3D cells (tetrahedron, hexahedron, prism,
    // pyramid, and their second-order variants).
    bool
    is_volume_element(const int type)
    {
      switch (type)
        {
          case 4:
          case 5:
          case 6:
          case 7:
          case 11:
          case 12:
          case 13:
          case 14:
          case 17:
          case 18:
          case 19:
            return true;
          default:
            return false;
        }
    }
  } // namespace

  int
  mesh_dimension(const std::string &msh_file)
  {
    std::ifstream in(msh_file);
    if (!in)
      throw MeshError("Cannot open the mesh file '" + msh_file + "'.");

    std::string line;
    std::getline(in, line);
    if (line.rfind("$MeshFormat", 0) != 0)
      throw MeshError("'" + msh_file + "' is not a Gmsh mesh file.");
    double version = 0;
    int    binary  = 0;
    in >> version >> binary;
    if (binary != 0)
      throw MeshError("'" + msh_file + "' is a binary Gmsh file; deal.II reads ASCII only.");

    while (std::getline(in, line))
      if (line.rfind("$Elements", 0) == 0)
        break;
    if (!in)
      throw MeshError("'" + msh_file + "' has no $Elements section.");

    if (version >= 4)
      {
        // MSH 4: blocks of "entityDim entityTag elementType numElements" and their rows.
        std::size_t n_blocks, n_elements, min_tag, max_tag;
        in >> n_blocks >> n_elements >> min_tag >> max_tag;
        for (std::size_t b = 0; b < n_blocks; ++b)
          {
            int         entity_dim, entity_tag, type;
            std::size_t n;
            in >> entity_dim >> entity_tag >> type >> n;
            if (is_volume_element(type))
              return 3;
            std::getline(in, line);
            for (std::size_t i = 0; i < n; ++i)
              std::getline(in, line);
          }
      }
    else
      {
        // MSH 2: one row per element, "number type ...".
        std::size_t n;
        in >> n;
        std::getline(in, line);
        for (std::size_t i = 0; i < n; ++i)
          {
            std::getline(in, line);
            std::istringstream row(line);
            int                number, type;
            row >> number >> type;
            if (is_volume_element(type))
              return 3;
          }
      }
    return 2;
  }

  template <int dim>
  void
  read_mesh(const std::string &msh_file, dealii::Triangulation<dim> &tria)
  {
    std::ifstream in(msh_file);
    if (!in)
      throw MeshError("Cannot open the mesh file '" + msh_file + "'.");
    dealii::GridIn<dim> grid_in(tria);
    try
      {
        grid_in.read_msh(in);
      }
    catch (const dealii::ExceptionBase &e)
      {
        std::ostringstream reason;
        e.print_info(reason);
        throw MeshError("deal.II could not read the mesh '" + msh_file +
                        "': " + reason.str());
      }

    // A cell without a physical group gets material id 0; a boundary face without one
    // gets boundary id 0. Neither has a meaning in the tag table.
    for (const auto &cell : tria.active_cell_iterators())
      {
        if (cell->material_id() == 0)
          throw MeshError("The mesh '" + msh_file + "' has a cell at " +
                          where(cell->center()) +
                          " m in no physical group (material id 0).");
        for (const auto &face : cell->face_iterators())
          if (face->at_boundary() && face->boundary_id() == 0)
            throw MeshError("The mesh '" + msh_file + "' has a boundary face at " +
                            where(face->center()) +
                            " m in no physical group (boundary id 0).");
      }
  }

  template <int dim>
  void
  flatten_mesh(const dealii::Triangulation<dim> &refined, dealii::Triangulation<dim> &flat)
  {
    std::vector<dealii::Point<dim>>    vertices = refined.get_vertices();
    std::vector<dealii::CellData<dim>> cells;
    dealii::SubCellData                faces;
    cells.reserve(refined.n_active_cells());
    for (const auto &cell : refined.active_cell_iterators())
      {
        dealii::CellData<dim> c(cell->n_vertices());
        for (const unsigned int v : cell->vertex_indices())
          c.vertices[v] = cell->vertex_index(v);
        c.material_id = cell->material_id();
        cells.push_back(c);
        for (const unsigned int f : cell->face_indices())
          if (cell->face(f)->at_boundary())
            {
              dealii::CellData<dim - 1> face(cell->face(f)->n_vertices());
              for (const unsigned int v : cell->face(f)->vertex_indices())
                face.vertices[v] = cell->face(f)->vertex_index(v);
              face.boundary_id = cell->face(f)->boundary_id();
              if constexpr (dim == 2)
                faces.boundary_lines.push_back(face);
              else
                faces.boundary_quads.push_back(face);
            }
      }
    // the vertices of coarser levels that refinement did not keep (none under global
    // refinement), out of the list
    dealii::GridTools::delete_unused_vertices(vertices, cells, faces);
    flat.create_triangulation(vertices, cells, faces);
  }

  template <int dim>
  MeshCensus
  take_census(const dealii::Triangulation<dim> &tria)
  {
    MeshCensus census;
    for (const auto &cell : tria.active_cell_iterators())
      {
        ++census.n_cells;
        ++census.cells_per_material[cell->material_id()];
        for (const unsigned int f : cell->face_indices())
          {
            if (cell->face(f)->at_boundary())
              ++census.faces_per_boundary[cell->face(f)->boundary_id()];
            else
              {
                // Count each interior face once, from the cell with the lower material id.
                const auto mine  = cell->material_id();
                const auto other = cell->neighbor(f)->material_id();
                if (mine < other)
                  ++census.faces_per_interface[{mine, other}];
              }
          }
      }
    return census;
  }

  std::string
  material_name(const dealii::types::material_id id)
  {
    for (const auto &[name, tag] : tags::material::all())
      if (tag == id)
        return name;
    return id == 0 ? "untagged" : "unknown(" + std::to_string(id) + ")";
  }

  std::string
  boundary_name(const dealii::types::boundary_id id)
  {
    for (const auto &[name, tag] : tags::boundary::all())
      if (tag == id)
        return name;
    return id == 0 ? "untagged" : "unknown(" + std::to_string(id) + ")";
  }

  BentTubeManifold::BentTubeManifold(const dealii::Point<3> &center, const dealii::Point<3> &start,
                                     const dealii::Tensor<1, 3> &tangent)
    : dealii::ChartManifold<3, 3, 3>(2 * M_PI * dealii::Tensor<1, 3>(dealii::Point<3>(0, 1, 0))) // theta
    , center(center)
    , radius((start - center).norm())
  {
    e1 = (start - center) / radius;
    e2 = tangent - (tangent * e1) * e1;
    e2 /= e2.norm();
    e3 = dealii::cross_product_3d(e1, e2);
  }

  std::unique_ptr<dealii::Manifold<3, 3>>
  BentTubeManifold::clone() const
  {
    return std::make_unique<BentTubeManifold>(center, center + radius * e1, e2);
  }

  dealii::Point<3>
  BentTubeManifold::pull_back(const dealii::Point<3> &x) const
  {
    const dealii::Tensor<1, 3> d = x - center;
    const double q1 = d * e1, q2 = d * e2, q3 = d * e3;
    const double a  = std::hypot(q1, q2) - radius; // outward from the arc, in its plane
    return dealii::Point<3>(std::hypot(a, q3), std::atan2(q3, a), std::atan2(q2, q1));
  }

  dealii::Point<3>
  BentTubeManifold::push_forward(const dealii::Point<3> &chart) const
  {
    const double w = chart[0], theta = chart[1], psi = chart[2];
    const double rho = radius + w * std::cos(theta);
    return center + rho * (std::cos(psi) * e1 + std::sin(psi) * e2) + w * std::sin(theta) * e3;
  }

  dealii::DerivativeForm<1, 3, 3>
  BentTubeManifold::push_forward_gradient(const dealii::Point<3> &chart) const
  {
    const double w = chart[0], theta = chart[1], psi = chart[2];
    const dealii::Tensor<1, 3> radial = std::cos(psi) * e1 + std::sin(psi) * e2;
    const dealii::Tensor<1, 3> along  = -std::sin(psi) * e1 + std::cos(psi) * e2;
    const dealii::Tensor<1, 3> columns[3] = {
      std::cos(theta) * radial + std::sin(theta) * e3,               // d/dw
      w * (-std::sin(theta) * radial + std::cos(theta) * e3),        // d/dtheta
      (radius + w * std::cos(theta)) * along};                       // d/dpsi
    dealii::DerivativeForm<1, 3, 3> gradient;
    for (unsigned int i = 0; i < 3; ++i)
      for (unsigned int j = 0; j < 3; ++j)
        gradient[i][j] = columns[j][i];
    return gradient;
  }

  double
  BentTubeManifold::distance_from_axis(const dealii::Point<3> &x) const
  {
    return pull_back(x)[0];
  }

  unsigned int
  attach_tube_manifolds(dealii::Triangulation<3> &tria, const dealii::Tensor<1, 3> &axis,
                        const dealii::Point<3> &point, const double radius,
                        const std::vector<double> &bend_center)
  {
    constexpr dealii::types::manifold_id wall_id = 2, lumen_id = 3;
    std::function<double(const dealii::Point<3> &)> from_axis;
    std::unique_ptr<BentTubeManifold> bent;
    const dealii::Point<3>            center =
      bend_center.empty() ? dealii::Point<3>() :
                            dealii::Point<3>(bend_center[0], bend_center[1], bend_center[2]);
    if (bend_center.empty())
      from_axis = [&](const dealii::Point<3> &x) {
        dealii::Tensor<1, 3> r = x - point;
        r -= (r * axis) * axis;
        return r.norm();
      };
    else
      {
        bent      = std::make_unique<BentTubeManifold>(center, point, axis);
        from_axis = [&](const dealii::Point<3> &x) { return bent->distance_from_axis(x); };
        // first the lumens' and the flap's cells, so that the wall's cells and faces
        // below overwrite the faces and edges they share
        for (const auto &cell : tria.active_cell_iterators())
          cell->set_all_manifold_ids(lumen_id);
      }
    const double tolerance = 1e-6 * radius; // the mesh's points are exact to round-off
    unsigned int on_tubes  = 0;
    for (const auto &cell : tria.active_cell_iterators())
      {
        bool outside = true;
        for (const unsigned int v : cell->vertex_indices())
          outside = outside && from_axis(cell->vertex(v)) >= radius - tolerance;
        if (outside)
          {
            cell->set_all_manifold_ids(wall_id);
            ++on_tubes;
          }
      }
    for (const auto &cell : tria.active_cell_iterators())
      for (const auto &face : cell->face_iterators())
        {
          bool at_radius = true;
          for (const unsigned int v : face->vertex_indices())
            at_radius = at_radius && std::abs(from_axis(face->vertex(v)) - radius) <= tolerance;
          if (at_radius)
            face->set_all_manifold_ids(wall_id);
        }
    if (bent)
      {
        // the cylinders about the arc's own axis, through its centre normal to its plane
        const dealii::Tensor<1, 3> normal =
          dealii::cross_product_3d(point - center, axis) / ((point - center).norm() * axis.norm());
        tria.set_manifold(wall_id, *bent);
        tria.set_manifold(lumen_id, dealii::CylindricalManifold<3>(normal, center));
      }
    else
      tria.set_manifold(wall_id, dealii::CylindricalManifold<3>(axis, point));
    return on_tubes;
  }

  template void
  read_mesh<2>(const std::string &, dealii::Triangulation<2> &);
  template void
  read_mesh<3>(const std::string &, dealii::Triangulation<3> &);
  template void
  flatten_mesh<2>(const dealii::Triangulation<2> &, dealii::Triangulation<2> &);
  template void
  flatten_mesh<3>(const dealii::Triangulation<3> &, dealii::Triangulation<3> &);
  template MeshCensus
  take_census<2>(const dealii::Triangulation<2> &);
  template MeshCensus
  take_census<3>(const dealii::Triangulation<3> &);
} // namespace aortic
