// mesh_info: read a mesh written by meshing/ with deal.II and say what deal.II sees in it:
// cells per material id, boundary faces per boundary id, faces per material interface.
// With --json the same as one JSON object on stdout (used by the tests of the contract
// between meshing/ and solver/). With --volumes N: the volume [m^3 in 3D, m^2 in 2D] of
// each material as the solver sees it, after N uniform refinements, its cells curved by
// the manifolds the mesh's sidecar records (a tube's, straight or bent) and mapped by
// the solver's Q2 mapping, as JSON.
//
//   mesh_info [--json] mesh.msh
//   mesh_info --volumes N mesh.msh

#include <aortic/mesh.h>
#include <aortic/parameters.h>

#include <deal.II/base/quadrature_lib.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_q.h>
#include <deal.II/grid/tria.h>

#include <iomanip>
#include <iostream>
#include <map>
#include <string>

namespace
{
  void
  print_text(const aortic::MeshCensus &census, const int dim)
  {
    std::cout << "dimension " << dim << ", " << census.n_cells << " cells\n"
              << "cells per material id:\n";
    for (const auto &[id, n] : census.cells_per_material)
      std::cout << "  " << id << "  " << aortic::material_name(id) << ": " << n << '\n';
    std::cout << "faces per boundary id:\n";
    for (const auto &[id, n] : census.faces_per_boundary)
      std::cout << "  " << id << "  " << aortic::boundary_name(id) << ": " << n << '\n';
    std::cout << "interior faces per material interface:\n";
    for (const auto &[ids, n] : census.faces_per_interface)
      std::cout << "  " << ids.first << "-" << ids.second << "  "
                << aortic::material_name(ids.first) << " | "
                << aortic::material_name(ids.second) << ": " << n << '\n';
  }

  void
  print_json(const aortic::MeshCensus &census, const int dim)
  {
    std::cout << "{\"dim\": " << dim << ", \"n_cells\": " << census.n_cells
              << ", \"cells_per_material\": {";
    const char *sep = "";
    for (const auto &[id, n] : census.cells_per_material)
      {
        std::cout << sep << '"' << id << "\": " << n;
        sep = ", ";
      }
    std::cout << "}, \"faces_per_boundary\": {";
    sep = "";
    for (const auto &[id, n] : census.faces_per_boundary)
      {
        std::cout << sep << '"' << id << "\": " << n;
        sep = ", ";
      }
    std::cout << "}, \"faces_per_interface\": {";
    sep = "";
    for (const auto &[ids, n] : census.faces_per_interface)
      {
        std::cout << sep << '"' << ids.first << '-' << ids.second << "\": " << n;
        sep = ", ";
      }
    std::cout << "}}\n";
  }

  template <int dim>
  void
  describe(const std::string &file, const bool json)
  {
    dealii::Triangulation<dim> tria;
    aortic::read_mesh(file, tria);
    const auto census = aortic::take_census(tria);
    if (json)
      print_json(census, dim);
    else
      print_text(census, dim);
  }

  template <int dim>
  void
  print_volumes(const std::string &file, const unsigned int refinements)
  {
    dealii::Triangulation<dim> tria;
    aortic::read_mesh(file, tria);
    if constexpr (dim == 3)
      {
        aortic::parameters::Mesh mesh;
        mesh.file = file;
        mesh.read_sidecar_cylinder();
        if (!mesh.cylindrical_manifold_axis.empty())
          mesh.attach_tube_manifolds(tria);
      }
    tria.refine_global(refinements);
    const dealii::MappingQ<dim> mapping(2); // the solver's, for its Q2 elements
    const dealii::FE_Q<dim>     fe(1);      // none of its shape functions are used
    dealii::FEValues<dim>       values(mapping, fe, dealii::QGauss<dim>(4),
                                 dealii::update_JxW_values);
    std::map<dealii::types::material_id, double> volume;
    for (const auto &cell : tria.active_cell_iterators())
      {
        values.reinit(cell);
        for (const unsigned int q : values.quadrature_point_indices())
          volume[cell->material_id()] += values.JxW(q);
      }
    std::cout << std::setprecision(15) << "{\"refinements\": " << refinements
              << ", \"n_cells\": " << tria.n_active_cells() << ", \"volumes\": {";
    const char *sep = "";
    for (const auto &[id, v] : volume)
      {
        std::cout << sep << '"' << id << "\": " << v;
        sep = ", ";
      }
    std::cout << "}}\n";
  }
} // namespace

int
main(int argc, char **argv)
{
  bool        json = false;
  int         refinements = -1; // --volumes N
  std::string file;
  for (int i = 1; i < argc; ++i)
    {
      const std::string arg = argv[i];
      if (arg == "--json")
        json = true;
      else if (arg == "--volumes" && i + 1 < argc)
        {
          try
            {
              refinements = std::stoi(argv[++i]);
            }
          catch (const std::exception &)
            {
              refinements = -2;
            }
          if (refinements < 0 || refinements > 4)
            {
              std::cerr << "mesh_info: --volumes takes a number of refinements, 0 to 4\n";
              return 2;
            }
        }
      else if (arg == "-h" || arg == "--help")
        {
          std::cout << "usage: mesh_info [--json] mesh.msh\n"
                       "       mesh_info --volumes N mesh.msh\n";
          return 0;
        }
      else if (file.empty())
        file = arg;
      else
        {
          std::cerr << "mesh_info: unexpected argument '" << arg << "'\n";
          return 2;
        }
    }
  if (file.empty())
    {
      std::cerr << "usage: mesh_info [--json] mesh.msh\n";
      return 2;
    }

  try
    {
      const int dim = aortic::mesh_dimension(file);
      if (refinements >= 0)
        dim == 3 ? print_volumes<3>(file, refinements) : print_volumes<2>(file, refinements);
      else if (dim == 3)
        describe<3>(file, json);
      else
        describe<2>(file, json);
    }
  catch (const std::exception &e)
    {
      std::cerr << "mesh_info: " << e.what() << '\n';
      return 1;
    }
  return 0;
}
