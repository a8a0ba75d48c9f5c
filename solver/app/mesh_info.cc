// mesh_info: read a mesh written by meshing/ with deal.II and say what deal.II sees in it:
// cells per material id, boundary faces per boundary id, faces per material interface.
// With --json the same as one JSON object on stdout (used by the tests of the contract
// between meshing/ and solver/).
//
//   mesh_info [--json] mesh.msh

#include <aortic/mesh.h>

#include <deal.II/grid/tria.h>

#include <iostream>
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
} // namespace

int
main(int argc, char **argv)
{
  bool        json = false;
  std::string file;
  for (int i = 1; i < argc; ++i)
    {
      const std::string arg = argv[i];
      if (arg == "--json")
        json = true;
      else if (arg == "-h" || arg == "--help")
        {
          std::cout << "usage: mesh_info [--json] mesh.msh\n";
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
      if (aortic::mesh_dimension(file) == 3)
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
