#include <aortic/mesh.h>
#include <aortic/tags.h>

#include <deal.II/base/exceptions.h>
#include <deal.II/grid/grid_in.h>
#include <deal.II/grid/grid_tools.h>

#include <fstream>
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
