#include <aortic/mesh.h>
#include <aortic/parameters.h>
#include <aortic/tags.h>

#include "parameter_table.h"

#include <deal.II/base/exceptions.h>
#include <deal.II/base/function_parser.h>
#include <deal.II/base/patterns.h>
#include <deal.II/base/utilities.h>

#include <boost/property_tree/json_parser.hpp>
#include <boost/property_tree/ptree.hpp>

#include <algorithm>
#include <iomanip>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

namespace aortic
{
  using namespace dealii;

  ParameterError::ParameterError(const std::string &entry, const std::string &what)
    : std::runtime_error("Bad parameter '" + entry + "': " + what)
  {}

  std::vector<std::string>
  split_top_level(const std::string &s, const char sep)
  {
    std::vector<std::string> parts;
    std::string              current;
    int                      depth = 0;
    for (const char c : s)
      {
        if (c == '(')
          ++depth;
        else if (c == ')')
          --depth;
        if (c == sep && depth == 0)
          {
            parts.push_back(Utilities::trim(current));
            current.clear();
          }
        else
          current += c;
      }
    parts.push_back(Utilities::trim(current));
    // An empty string means an empty list, not one empty element.
    if (parts.size() == 1 && parts[0].empty())
      parts.clear();
    return parts;
  }

  namespace
  {
    template <typename IdType, typename Table>
    IdType
    parse_tag(const std::string &name_or_id, const std::string &entry, const Table &table,
              const char *kind)
    {
      const std::string s = Utilities::trim(name_or_id);
      for (const auto &[name, id] : table)
        if (name == s)
          return id;
      try
        {
          std::size_t pos = 0;
          const int   id  = std::stoi(s, &pos);
          if (pos == s.size() && id >= 0)
            return static_cast<IdType>(id);
        }
      catch (...)
        {}
      std::string names;
      for (const auto &[name, id] : table)
        names += (names.empty() ? "" : ", ") + name;
      throw ParameterError(entry, "'" + s + "' is neither a " + kind +
                                    " tag name of meshing/tags.json (" + names +
                                    ") nor a non-negative integer id");
    }

    // A number as a user wrote it (std::to_string would print 1e-06 as 0.000001).
    std::string
    format_number(const double x)
    {
      std::ostringstream s;
      s << x;
      return s.str();
    }

    // Every physical quantity must be positive (or non-negative) to mean anything.
    void
    require_positive(const double value, const std::string &entry, const bool allow_zero = false)
    {
      if (!std::isfinite(value) || value < 0 || (!allow_zero && value == 0))
        throw ParameterError(entry, "must be " +
                                      std::string(allow_zero ? "non-negative" : "positive") +
                                      ", got " + format_number(value));
    }

    // A factor that must shrink what it multiplies and keep it positive: in (0, 1).
    void
    require_fraction(const double value, const std::string &entry)
    {
      if (!(value > 0 && value < 1))
        throw ParameterError(entry, "must lie in (0, 1), got " + std::to_string(value));
    }

    // The "Additional information" of a deal.II exception, without file, line and stack.
    std::string
    short_message(const std::exception &e)
    {
      std::string       msg = e.what();
      const std::string key = "Additional information:";
      const auto        a   = msg.find(key);
      if (a != std::string::npos)
        msg = msg.substr(a + key.size());
      const auto b = msg.find("Stacktrace:");
      if (b != std::string::npos)
        msg = msg.substr(0, b);
      std::string out;
      bool        blank = false;
      for (const char c : msg)
        {
          const bool space = std::isspace(static_cast<unsigned char>(c));
          if (!(space && blank))
            out += space ? ' ' : c;
          blank = space;
        }
      return Utilities::trim(out);
    }

    std::string
    join(const std::vector<std::string> &parts)
    {
      std::string out;
      for (const auto &p : parts)
        out += (out.empty() ? "" : ", ") + p;
      return out;
    }

    // Checks that an expression parses with the variables x,y,(z),t and the constants.
    void
    check_expression(const std::vector<std::string> &components, const unsigned int dim,
                     const std::map<std::string, double> &constants, const std::string &entry)
    {
      if (components.size() != dim)
        throw ParameterError(entry, "needs " + std::to_string(dim) +
                                      " comma-separated components, got " +
                                      std::to_string(components.size()));
      try
        {
          FunctionParser<3> f(components.size());
          // Dimension-independent check: parse as 3D with x,y,z,t.
          f.initialize("x,y,z,t", components, constants, true);
          Point<3> p(0.1, 0.1, 0.1);
          for (unsigned int c = 0; c < components.size(); ++c)
            (void)f.value(p, c);
        }
      catch (const ExceptionBase &e)
        {
          throw ParameterError(entry, "expression '" + join(components) +
                                        "' does not parse: " + short_message(e));
        }
      catch (const std::exception &e)
        {
          throw ParameterError(entry, "expression '" + join(components) +
                                        "' does not parse: " + e.what());
        }
    }

    // The items 'boundary: rest; boundary: rest' of an entry, each boundary once: the
    // boundary id and the rest, the whole item for messages. @p form names the item's form.
    struct BoundaryItem
    {
      types::boundary_id boundary_id;
      std::string        rest, item;
    };
    std::vector<BoundaryItem>
    parse_boundary_items(const std::string &value, const std::string &entry,
                         const std::string &form)
    {
      std::vector<BoundaryItem>    result;
      std::set<types::boundary_id> seen;
      for (const auto &item : split_top_level(value, ';'))
        {
          const auto colon = item.find(':');
          if (colon == std::string::npos)
            throw ParameterError(entry, "item '" + item + "' is not of the form '" + form + "'");
          const types::boundary_id b = parse_boundary(item.substr(0, colon), entry);
          if (!seen.insert(b).second)
            throw ParameterError(entry, "boundary '" + Utilities::trim(item.substr(0, colon)) +
                                          "' appears twice");
          result.push_back({b, item.substr(colon + 1), item});
        }
      return result;
    }

    std::vector<BoundaryExpression>
    parse_boundary_expressions(const std::string &value, const unsigned int dim,
                               const std::map<std::string, double> &constants,
                               const std::string &entry)
    {
      std::vector<BoundaryExpression> result;
      for (const auto &item : parse_boundary_items(value, entry, "boundary: expr_x, expr_y"))
        {
          BoundaryExpression be;
          be.boundary_id = item.boundary_id;
          be.components  = split_top_level(item.rest, ',');
          check_expression(be.components, dim, constants, entry);
          result.push_back(be);
        }
      return result;
    }

    std::vector<types::boundary_id>
    parse_boundary_list(const std::string &value, const std::string &entry)
    {
      std::vector<types::boundary_id> ids;
      for (const auto &s : split_top_level(value, ','))
        ids.push_back(parse_boundary(s, entry));
      return ids;
    }

    std::vector<types::material_id>
    parse_material_list(const std::string &value, const std::string &entry)
    {
      std::vector<types::material_id> ids;
      for (const auto &s : split_top_level(value, ','))
        ids.push_back(parse_material(s, entry));
      return ids;
    }

    std::vector<double>
    parse_doubles(const std::string &value, const std::string &entry)
    {
      std::vector<double> result;
      for (const auto &s : split_top_level(value, ','))
        {
          try
            {
              std::size_t pos = 0;
              result.push_back(std::stod(s, &pos));
              if (pos != s.size() || !std::isfinite(result.back()))
                throw std::invalid_argument(s);
            }
          catch (...)
            {
              throw ParameterError(entry, "'" + s + "' is not a finite number");
            }
        }
      return result;
    }
  } // namespace

  types::boundary_id
  parse_boundary(const std::string &name_or_id, const std::string &entry)
  {
    return parse_tag<types::boundary_id>(name_or_id, entry, tags::boundary::all(), "boundary");
  }

  types::material_id
  parse_material(const std::string &name_or_id, const std::string &entry)
  {
    return parse_tag<types::material_id>(name_or_id, entry, tags::material::all(), "material");
  }

  namespace parameters
  {
    using internal::Subsection;

    // ------------------------------------------------------------------ Mesh
    namespace
    {
      const Subsection<Mesh> &
      mesh_entries()
      {
        static const Subsection<Mesh> entries(
          "Mesh",
          {
            {"File", &Mesh::file, "", Patterns::Anything(),
             "ASCII Gmsh mesh (.msh, MSH 2.2 or 4.1) written by meshing/. Lengths in "
             "m. Physical surface tags are material ids, physical curve tags boundary "
             "ids (meshing/tags.json)."},
            {"Global refinements", &Mesh::global_refinements, "0", Patterns::Integer(0, 10),
             "Number of uniform refinements of the mesh read from the file [1], made by "
             "p4est on the processes: the mesh as read is on every process, each refined "
             "cell only on the process that owns it and on those that have it as a ghost."},
            {"Spherical manifold boundaries", &Mesh::spherical_manifold_boundaries_text,
             "", Patterns::Anything(),
             "Comma-separated boundary names/ids that lie on a circle (sphere) with "
             "the center below; new vertices on them are placed on the circle. "
             "Empty: the circle the mesh's sidecar (the .json that meshing/ writes "
             "beside the .msh) records, e.g. Turek-Hron's cylinder, or none."},
            {"Spherical manifold center", &Mesh::spherical_manifold_center_text,
             "", Patterns::Anything(),
             "Center of that circle, comma-separated coordinates [m]; with empty "
             "boundaries, the sidecar's."},
            {"Cylindrical manifold axis", &Mesh::cylindrical_manifold_axis_text,
             "", Patterns::Anything(),
             "3D: direction of the axis of a cylindrical manifold, 3 comma-separated "
             "components [1]: every cell with all vertices at least the radius below "
             "from the axis (a tube's wall) follows cylinders about it, and so do the "
             "faces at that radius (the lumen's surface). Empty: the cylinder the "
             "mesh's sidecar records (the tube of meshing/), or none."},
            {"Cylindrical manifold point", &Mesh::cylindrical_manifold_point_text,
             "", Patterns::Anything(),
             "A point on that axis, 3 comma-separated coordinates [m]."},
            {"Cylindrical manifold radius", &Mesh::cylindrical_manifold_radius,
             "0", Patterns::Double(0),
             "The radius [m] from which on the cells follow the cylinders."},
            {"Cylindrical manifold bend center", &Mesh::cylindrical_manifold_bend_center_text,
             "", Patterns::Anything(),
             "A curved tube: the centre of the arc its axis follows from the point above "
             "along the axis above, 3 comma-separated coordinates [m]; the wall's cells "
             "follow tubes about the arc, the other cells cylinders about the arc's own "
             "axis. Empty: straight, unless the sidecar's cylinder has a bend_center (a "
             "tbad mesh with bend_radius)."},
          });
        return entries;
      }
    } // namespace

    void
    Mesh::declare_parameters(ParameterHandler &prm)
    {
      mesh_entries().declare(prm);
    }

    void
    Mesh::parse_parameters(ParameterHandler &prm)
    {
      const auto &entries = mesh_entries();
      entries.read(prm, *this);
      spherical_manifold_boundaries =
        parse_boundary_list(spherical_manifold_boundaries_text,
                            "Mesh/Spherical manifold boundaries");
      spherical_manifold_center =
        parse_doubles(spherical_manifold_center_text, "Mesh/Spherical manifold center");
      // The sidecar's circle, when the file names none, written back into the entries: so
      // used_parameters.prm says what was used, and a checkpoint's fingerprint is the same
      // whether the file or the sidecar names the circle.
      if (spherical_manifold_boundaries.empty())
        {
          const std::string names = read_sidecar_manifold();
          if (!names.empty())
            {
              std::ostringstream center;
              for (std::size_t d = 0; d < spherical_manifold_center.size(); ++d)
                center << (d ? ", " : "") << spherical_manifold_center[d];
              spherical_manifold_boundaries_text = names;
              spherical_manifold_center_text     = center.str();
              entries.write_back(prm, &Mesh::spherical_manifold_boundaries_text, names);
              entries.write_back(prm, &Mesh::spherical_manifold_center_text, center.str());
            }
        }
      cylindrical_manifold_axis =
        parse_doubles(cylindrical_manifold_axis_text, "Mesh/Cylindrical manifold axis");
      cylindrical_manifold_point =
        parse_doubles(cylindrical_manifold_point_text, "Mesh/Cylindrical manifold point");
      cylindrical_manifold_bend_center = parse_doubles(cylindrical_manifold_bend_center_text,
                                                       "Mesh/Cylindrical manifold bend center");
      if (cylindrical_manifold_axis.empty())
        {
          read_sidecar_cylinder(); // written back, as the circle above
          if (!cylindrical_manifold_axis.empty())
            {
              auto list = [](const std::vector<double> &v) {
                std::ostringstream out;
                out << std::setprecision(12);
                for (std::size_t d = 0; d < v.size(); ++d)
                  out << (d ? ", " : "") << v[d];
                return out.str();
              };
              cylindrical_manifold_axis_text  = list(cylindrical_manifold_axis);
              cylindrical_manifold_point_text = list(cylindrical_manifold_point);
              entries.write_back(prm, &Mesh::cylindrical_manifold_axis_text,
                                 cylindrical_manifold_axis_text);
              entries.write_back(prm, &Mesh::cylindrical_manifold_point_text,
                                 cylindrical_manifold_point_text);
              // The member keeps the sidecar's radius to the last digit; the entry says it
              // to 12.
              entries.write_back(prm, &Mesh::cylindrical_manifold_radius,
                                 list({cylindrical_manifold_radius}));
              if (!cylindrical_manifold_bend_center.empty())
                {
                  cylindrical_manifold_bend_center_text = list(cylindrical_manifold_bend_center);
                  entries.write_back(prm, &Mesh::cylindrical_manifold_bend_center_text,
                                     cylindrical_manifold_bend_center_text);
                }
            }
        }
      if (!cylindrical_manifold_axis.empty() &&
          (cylindrical_manifold_axis.size() != 3 || cylindrical_manifold_point.size() != 3))
        throw ParameterError("Mesh/Cylindrical manifold axis",
                             "needs 3 components, and Mesh/Cylindrical manifold point 3 "
                             "coordinates (a cylinder is a 3D manifold)");
      if (!cylindrical_manifold_bend_center.empty() &&
          (cylindrical_manifold_bend_center.size() != 3 || cylindrical_manifold_axis.empty()))
        throw ParameterError("Mesh/Cylindrical manifold bend center",
                             "needs 3 coordinates [m] and a cylinder (Mesh/Cylindrical "
                             "manifold axis) whose axis it bends");
    }

    void
    Mesh::attach_tube_manifolds(dealii::Triangulation<3> &tria) const
    {
      const auto &a = cylindrical_manifold_axis, &p = cylindrical_manifold_point;
      Tensor<1, 3> axis({a[0], a[1], a[2]});
      const Point<3> on_axis(p[0], p[1], p[2]);
      if (!(axis.norm() > 0))
        throw ParameterError("Mesh/Cylindrical manifold axis", "is the zero vector");
      axis /= axis.norm();
      const auto &bend_center = cylindrical_manifold_bend_center;
      if (!bend_center.empty())
        {
          const Point<3> center(bend_center[0], bend_center[1], bend_center[2]);
          const double   arc = (on_axis - center).norm();
          if (!(arc > cylindrical_manifold_radius) ||
              std::abs((on_axis - center) * axis) > 1e-9 * arc)
            throw ParameterError(
              "Mesh/Cylindrical manifold bend center",
              "must lie in the plane normal to the axis through its point, farther "
              "from it than the radius (the centre of the arc the axis bends along)");
        }
      if (aortic::attach_tube_manifolds(tria, axis, on_axis, cylindrical_manifold_radius,
                                        bend_center) == 0)
        throw ParameterError("Mesh/Cylindrical manifold radius",
                             "no cell lies outside " +
                               std::to_string(cylindrical_manifold_radius) +
                               " m from the axis: is it the lumen's radius?");
    }

    void
    Mesh::read_sidecar_cylinder()
    {
      const std::filesystem::path sidecar = std::filesystem::path(file).replace_extension(".json");
      if (file.empty() || !std::filesystem::exists(sidecar))
        return;
      boost::property_tree::ptree tree;
      boost::property_tree::read_json(sidecar.string(), tree); // read_sidecar_manifold checked it
      const auto manifolds = tree.get_child_optional("geometry_data.manifolds");
      if (!manifolds)
        return;
      for (const auto &[key, manifold] : *manifolds)
        {
          (void)key;
          if (manifold.get<std::string>("kind", "") != "cylinder")
            continue;
          for (const auto &[k, c] : manifold.get_child("axis"))
            cylindrical_manifold_axis.push_back(c.get_value<double>());
          for (const auto &[k, c] : manifold.get_child("point"))
            cylindrical_manifold_point.push_back(c.get_value<double>());
          cylindrical_manifold_radius = manifold.get<double>("radius");
          if (const auto center = manifold.get_child_optional("bend_center"))
            {
              cylindrical_manifold_bend_center.clear(); // the sidecar's, with its cylinder
              for (const auto &[k, c] : *center)
                cylindrical_manifold_bend_center.push_back(c.get_value<double>());
            }
          return;
        }
    }

    std::string
    Mesh::read_sidecar_manifold()
    {
      // meshing/ writes <name>.json beside <name>.msh; its geometry_data.manifolds lists the
      // curved boundaries, so that parameter files need not repeat them.
      const std::filesystem::path sidecar = std::filesystem::path(file).replace_extension(".json");
      if (file.empty() || !std::filesystem::exists(sidecar))
        return "";
      boost::property_tree::ptree tree;
      try
        {
          boost::property_tree::read_json(sidecar.string(), tree);
        }
      catch (const std::exception &e)
        {
          throw ParameterError("Mesh/File", "its sidecar " + sidecar.string() +
                                              " is not JSON: " + e.what());
        }
      const auto manifolds = tree.get_child_optional("geometry_data.manifolds");
      if (!manifolds)
        return "";
      unsigned int circles = 0;
      std::string  names;
      for (const auto &[key, manifold] : *manifolds)
        {
          (void)key;
          if (manifold.get<std::string>("kind", "") != "circle")
            continue;
          if (++circles > 1)
            throw ParameterError("Mesh/File", "its sidecar " + sidecar.string() +
                                                " records more than one circle; name one in "
                                                "Mesh/Spherical manifold boundaries and center");
          spherical_manifold_center.clear();
          for (const auto &[k, c] : manifold.get_child("center"))
            spherical_manifold_center.push_back(c.get_value<double>());
          for (const auto &[name, id] : manifold.get_child("boundaries"))
            {
              spherical_manifold_boundaries.push_back(
                static_cast<types::boundary_id>(id.get_value<int>()));
              names += (names.empty() ? "" : ", ") + name;
            }
        }
      return names;
    }

    // ------------------------------------------------------------------ FE
    namespace
    {
      const Subsection<FiniteElements> &
      finite_element_entries()
      {
        static const Subsection<FiniteElements> entries(
          "Finite elements",
          {
            {"Polynomial degree", &FiniteElements::degree, "2", Patterns::Integer(2, 5),
             "k: continuous Q_k velocity and displacement, discontinuous P_{k-1} "
             "pressure (inf-sup stable for k >= 2) [1]."},
            {"Mapping degree", &FiniteElements::mapping_degree, "0", Patterns::Integer(0, 5),
             "Degree of the polynomial mapping that represents curved boundaries; 0 "
             "means the velocity degree k [1]."},
          });
        return entries;
      }
    } // namespace

    void
    FiniteElements::declare_parameters(ParameterHandler &prm)
    {
      finite_element_entries().declare(prm);
    }

    void
    FiniteElements::parse_parameters(ParameterHandler &prm)
    {
      finite_element_entries().read(prm, *this);
      if (mapping_degree == 0)
        mapping_degree = degree;
    }

    // ------------------------------------------------------------------ Fluid
    namespace
    {
      const Subsection<Fluid> &
      fluid_entries()
      {
        static const Subsection<Fluid> entries(
          "Fluid",
          {
            {"Density", &Fluid::density, "1000", Patterns::Double(),
             "Fluid density rho_f [kg/m^3], positive."},
            {"Kinematic viscosity", &Fluid::kinematic_viscosity, "1e-3", Patterns::Double(),
             "Kinematic viscosity nu_f [m^2/s], positive; the dynamic viscosity is "
             "rho_f nu_f [Pa s]."},
            {"Material ids", &Fluid::material_ids_text, "fluid", Patterns::Anything(),
             "Comma-separated material names/ids of the cells that are fluid."},
            {"Body force", &Fluid::body_force_text, "0", Patterns::Anything(),
             "Body force per unit mass f_f [m/s^2], one muparser expression of "
             "x,y,(z) [m] and t [s] per component, comma-separated; a single 0 "
             "is zero in every component."},
            {"Convection stabilization", &Fluid::convection_stabilization_text,
             "none", Patterns::Selection("none|SUPG"),
             "none: the Galerkin form. SUPG: streamline-upwind Petrov-Galerkin, the momentum "
             "equation's strong residual (time derivative, ALE convection, pressure gradient, "
             "viscous term, body force) tested with tau (v - w) . grad psi in every fluid cell, "
             "tau = [(2/dt)^2 + (2|v - w|/h)^2 + (4 nu/h^2)^2]^(-1/2) [s] with h the cell's "
             "length along the flow divided by the polynomial degree (current configuration). "
             "Consistent (the exact solution satisfies it); needed where the cell Reynolds "
             "number |v - w| h / nu is much larger than 1, where the Galerkin form grows "
             "node-to-node oscillations of the velocity."},
          });
        return entries;
      }
    } // namespace

    void
    Fluid::declare_parameters(ParameterHandler &prm)
    {
      fluid_entries().declare(prm);
    }

    void
    Fluid::parse_parameters(ParameterHandler &prm)
    {
      fluid_entries().read(prm, *this);
      material_ids = parse_material_list(material_ids_text, "Fluid/Material ids");
      body_force   = split_top_level(body_force_text, ',');
      supg         = convection_stabilization_text == "SUPG";
      require_positive(density, "Fluid/Density");
      require_positive(kinematic_viscosity, "Fluid/Kinematic viscosity");
    }

    // ------------------------------------------------------------------ Solid
    namespace
    {
      const Subsection<Solid> &
      solid_entries()
      {
        static const Subsection<Solid> entries(
          "Solid",
          {
            {"Density", &Solid::density, "1000", Patterns::Double(),
             "Solid density rho_s in the reference configuration [kg/m^3], "
             "positive."},
            {"Young's modulus", &Solid::youngs_modulus, "1.4e6", Patterns::Double(),
             "Young's modulus E_s of the St. Venant-Kirchhoff material [Pa], "
             "positive. (Turek-Hron: mu_s = E/(2(1+nu)) = 0.5e6 Pa with nu = 0.4 "
             "gives E = 1.4e6 Pa.)"},
            {"Young's modulus by material", &Solid::youngs_modulus_by_material_text, "",
             Patterns::Anything(),
             "E [Pa] of solid materials whose modulus is not Young's modulus, as "
             "'materials: E; materials: E' (material names or ids, comma-separated; e.g. "
             "'flap, entry_tear: 4e5'); every material named must be in Material ids. "
             "Poisson's ratio is shared. Empty: every solid has Young's modulus."},
            {"Poisson's ratio", &Solid::poisson_ratio, "0.4", Patterns::Double(),
             "Poisson's ratio nu_s [1], in [0, 0.5); lambda_s = 2 nu mu/(1-2 nu)."},
            {"Material ids", &Solid::material_ids_text, "", Patterns::Anything(),
             "Comma-separated material names/ids of the cells that are solid."},
            {"Rigid material ids", &Solid::rigid_material_ids_text, "", Patterns::Anything(),
             "Comma-separated solid materials that are rigid and fixed: v = u = 0 on "
             "all their DoFs (the bar of CFD1-3). They must also be in Material ids."},
            {"Body force", &Solid::body_force_text, "0", Patterns::Anything(),
             "Body force per unit reference mass f_s [m/s^2] (gravity for CSM: "
             "'0, -2'), muparser expressions of x,y,(z) [m], t [s]; a single 0 is "
             "zero in every component."},
            {"Foundation stiffness", &Solid::foundation_stiffness, "0", Patterns::Double(0),
             "kappa [Pa/m^2] of a spring per volume in every solid cell, the force "
             "-kappa u per reference volume: in 2D it stands in for the hoop "
             "stiffness of a tube of radius r whose section the mesh is, kappa ~ "
             "E / r^2 (a wall of thickness h then holds a pressure p with u ~ p r^2 "
             "/ (E h), as the tube does); 0: none."},
            {"Foundation damping", &Solid::foundation_damping, "0", Patterns::Double(0),
             "eta [Pa s/m^2] of a dashpot per volume in every solid cell, the force "
             "-eta du/dt per reference volume: the wall's viscous damping; 0: none."},
          });
        return entries;
      }
    } // namespace

    void
    Solid::declare_parameters(ParameterHandler &prm)
    {
      solid_entries().declare(prm);
    }

    void
    Solid::parse_parameters(ParameterHandler &prm)
    {
      solid_entries().read(prm, *this);
      material_ids = parse_material_list(material_ids_text, "Solid/Material ids");
      rigid_material_ids =
        parse_material_list(rigid_material_ids_text, "Solid/Rigid material ids");
      body_force = split_top_level(body_force_text, ',');
      for (const auto r : rigid_material_ids)
        if (std::find(material_ids.begin(), material_ids.end(), r) == material_ids.end())
          throw ParameterError("Solid/Rigid material ids",
                               "material " + std::to_string(r) + " is not in Solid/Material ids");
      require_positive(density, "Solid/Density");
      require_positive(youngs_modulus, "Solid/Young's modulus");
      youngs_modulus_by_material.clear();
      const std::string entry = "Solid/Young's modulus by material";
      for (const std::string &item : split_top_level(youngs_modulus_by_material_text, ';'))
        {
          if (item.find_first_not_of(" \t") == std::string::npos)
            continue;
          const auto colon = item.rfind(':');
          if (colon == std::string::npos)
            throw ParameterError(entry, "'" + item + "' is not 'materials: E' (E in Pa)");
          double E = 0;
          try
            {
              std::size_t used = 0;
              const std::string value = item.substr(colon + 1);
              E = std::stod(value, &used);
              if (value.find_first_not_of(" \t", used) != std::string::npos)
                throw std::invalid_argument(value);
            }
          catch (const std::logic_error &)
            {
              throw ParameterError(entry, "'" + item.substr(colon + 1) +
                                            "' is not a number (E in Pa) in '" + item + "'");
            }
          if (!(E > 0) || !std::isfinite(E))
            throw ParameterError(entry, "E must be positive and finite [Pa], got '" +
                                          item.substr(colon + 1) + "' in '" + item + "'");
          const auto materials = parse_material_list(item.substr(0, colon), entry);
          if (materials.empty())
            throw ParameterError(entry, "'" + item + "' names no material");
          for (const auto m : materials)
            {
              if (std::find(material_ids.begin(), material_ids.end(), m) == material_ids.end())
                throw ParameterError(entry, "material " + std::to_string(m) +
                                              " is not in Solid/Material ids");
              if (!youngs_modulus_by_material.emplace(m, E).second)
                throw ParameterError(entry, "material " + std::to_string(m) +
                                              " is given twice");
            }
        }
      if (!(poisson_ratio >= 0 && poisson_ratio < 0.5))
        throw ParameterError("Solid/Poisson's ratio",
                             "must lie in [0, 0.5) (0.5 is incompressible, which the "
                             "displacement formulation cannot represent), got " +
                               std::to_string(poisson_ratio));
    }

    double
    Solid::mu() const
    {
      return youngs_modulus / (2 * (1 + poisson_ratio));
    }

    double
    Solid::lambda() const
    {
      return 2 * poisson_ratio * mu() / (1 - 2 * poisson_ratio);
    }

    double
    Solid::youngs_modulus_of(const types::material_id m) const
    {
      const auto own = youngs_modulus_by_material.find(m);
      return own == youngs_modulus_by_material.end() ? youngs_modulus : own->second;
    }

    double
    Solid::mu(const types::material_id m) const
    {
      return youngs_modulus_of(m) / (2 * (1 + poisson_ratio));
    }

    double
    Solid::lambda(const types::material_id m) const
    {
      return 2 * poisson_ratio * mu(m) / (1 - 2 * poisson_ratio);
    }

    // ------------------------------------------------------------------ Inactive
    namespace
    {
      const Subsection<Inactive> &
      inactive_entries()
      {
        static const Subsection<Inactive> entries(
          "Inactive cells",
          {
            {"Material ids", &Inactive::material_ids_text, "", Patterns::Anything(),
             "Comma-separated materials left out of the problem: not assembled, their "
             "DoFs not shared with active cells fixed at zero. The CSM benchmarks "
             "put the Turek-Hron fluid here to solve for the bar alone."},
          });
        return entries;
      }
    } // namespace

    void
    Inactive::declare_parameters(ParameterHandler &prm)
    {
      inactive_entries().declare(prm);
    }

    void
    Inactive::parse_parameters(ParameterHandler &prm)
    {
      inactive_entries().read(prm, *this);
      material_ids = parse_material_list(material_ids_text, "Inactive cells/Material ids");
    }

    // ------------------------------------------------------------------ Mesh motion
    namespace
    {
      const Subsection<MeshMotion> &
      mesh_motion_entries()
      {
        static const Subsection<MeshMotion> entries(
          "Mesh motion",
          {
            {"Alpha_u", &MeshMotion::alpha_u, "1e-8", Patterns::Double(),
             "alpha_u of the harmonic mesh-motion equation -div(alpha_u J^-1 grad u) = "
             "0 in the fluid [m^2/s when compared with the solid kinematic row "
             "(du/dt - v, psi)]: positive and small, so that mesh motion does not feed "
             "back into the momentum balance."},
            {"Jacobian stiffening", &MeshMotion::jacobian_stiffening, "true", Patterns::Bool(),
             "true: -div(alpha_u J^-1 grad u) as in Schussnig et al. 2019 (compressed cells "
             "stiffen, which protects small cells); false: linear harmonic extension."},
            {"Cell size stiffening", &MeshMotion::cell_size_stiffening,
             "0", Patterns::Double(0., 4.),
             "exponent chi [1] of a second, static stiffening: alpha_u is multiplied "
             "by (|K_min| / |K|)^chi, |K| a cell's area (volume) in the reference "
             "configuration and |K_min| the smallest one, so small cells (near walls, "
             "the interface, corners) move nearly rigidly and large ones take up the "
             "deformation (Stein, Tezduyar and Benney 2003). 0 turns it off; 1 is "
             "the usual choice for large swings of a structure."},
            {"Quadrature", &MeshMotion::quadrature_text,
             "Gauss", Patterns::Selection("Gauss|Gauss-Lobatto"),
             "where the mesh-motion term is integrated: Gauss, the points of all "
             "other terms; Gauss-Lobatto (degree + 2 points per direction), which "
             "include the cell's vertices, so that the J^-1 stiffening also acts "
             "where a cell inverts first, at a vertex."},
          });
        return entries;
      }
    } // namespace

    void
    MeshMotion::declare_parameters(ParameterHandler &prm)
    {
      mesh_motion_entries().declare(prm);
    }

    void
    MeshMotion::parse_parameters(ParameterHandler &prm)
    {
      mesh_motion_entries().read(prm, *this);
      lobatto_quadrature = quadrature_text == "Gauss-Lobatto";
      require_positive(alpha_u, "Mesh motion/Alpha_u");
    }

    // ------------------------------------------------------------------ BCs
    namespace
    {
      const Subsection<BoundaryConditions> &
      boundary_condition_entries()
      {
        static const Subsection<BoundaryConditions> entries(
          "Boundary conditions",
          {
            {"Constants", &BoundaryConditions::constants_text, "", Patterns::Anything(),
             "Named constants for all expressions, 'name=value' comma-separated, e.g. "
             "'U=0.2, H=0.41' (the units are those of their use). pi is predefined."},
            {"Velocity", &BoundaryConditions::velocity_text, "", Patterns::Anything(),
             "Dirichlet velocity [m/s]: 'boundary: expr_x, expr_y; boundary: ...', "
             "boundary a tag name or id, expressions of x,y,(z) [m], t [s] and the "
             "constants. No-slip is 'wall: 0, 0'."},
            {"Displacement", &BoundaryConditions::displacement_text, "", Patterns::Anything(),
             "Dirichlet displacement [m], same format as Velocity; 'boundary: 0, 0' "
             "fixes a boundary. Fluid boundaries normally get u = 0 (mesh fixed)."},
            {"Do-nothing outflow", &BoundaryConditions::do_nothing_text, "", Patterns::Anything(),
             "Comma-separated boundaries with the do-nothing outflow condition "
             "(natural condition corrected by the Gamma_out term of the weak form). Any "
             "boundary not listed anywhere is traction-free."},
            {"Backflow stabilization", &BoundaryConditions::backflow_beta, "0", Patterns::Double(0),
             "beta [1] of the term -beta rho_f/2 (v.n)_- v added to the traction of "
             "the do-nothing boundaries (Esmaily Moghadam et al. 2011), (v.n)_- = "
             "min(v.n, 0): where flow re-enters through an outlet it takes out the "
             "kinetic energy the re-entering flow brings in (all of it at beta = 1); "
             "0: off."},
            {"Robin support", &BoundaryConditions::robin_support_text, "", Patterns::Anything(),
             "Spring-dashpot support of solid boundaries, the tissue around a vessel "
             "(Moireau et al. 2012): 'boundary: k_s, c_s; ...', the traction "
             "sigma n = -k_s u - c_s du/dt per reference area, k_s [Pa/m], c_s "
             "[Pa s/m]. In 2D it can stand in for a tube's hoop stiffness, "
             "k_s ~ E h / r^2."},
            {"Windkessel", &BoundaryConditions::windkessel_text, "", Patterns::Anything(),
             "Three-element Windkessel (RCR) outlets, the vascular bed beyond an "
             "outlet: 'boundary: R_p, C, R_d, P_ref[, P_0]; ...'. The boundary's "
             "traction is -p_out n with p_out = P_c + R_p Q, Q the volume flux out "
             "through it and C dP_c/dt = Q - (P_c - P_ref)/R_d, solved implicitly "
             "with Newton and the time scheme's theta; P_c(0) = P_0 (default "
             "P_ref). Units: Q per unit depth in 2D [m^2/s], so R_p, R_d [Pa s/m^2] "
             "and C [m^2/Pa]; in 3D [m^3/s], [Pa s/m^3], [m^3/Pa]; P_ref, P_0 [Pa]. "
             "The boundary must be a do-nothing outflow boundary."},
            {"Windkessel ramp time", &BoundaryConditions::windkessel_ramp_time,
             "0", Patterns::Double(0),
             "T [s]: the Windkessel outlets' pressures p_out are multiplied by "
             "(1 - cos(pi t / T)) / 2 up to t = T, so that a start from P_0 loads "
             "the walls smoothly instead of at once; 0: no ramp."},
          });
        return entries;
      }
    } // namespace

    void
    BoundaryConditions::declare_parameters(ParameterHandler &prm)
    {
      boundary_condition_entries().declare(prm);
    }

    void
    BoundaryConditions::parse_parameters(ParameterHandler &prm, const unsigned int dim)
    {
      boundary_condition_entries().read(prm, *this);
      constants.clear();
      constants["pi"] = M_PI;
      for (const auto &item : split_top_level(constants_text, ','))
        {
          const auto eq = item.find('=');
          if (eq == std::string::npos)
            throw ParameterError("Boundary conditions/Constants",
                                 "item '" + item + "' is not of the form name=value");
          const auto name  = Utilities::trim(item.substr(0, eq));
          const auto value = parse_doubles(item.substr(eq + 1), "Boundary conditions/Constants");
          if (value.size() != 1 || name.empty())
            throw ParameterError("Boundary conditions/Constants",
                                 "item '" + item + "' is not of the form name=value");
          constants[name] = value[0];
        }
      velocity = parse_boundary_expressions(velocity_text, dim, constants,
                                            "Boundary conditions/Velocity");
      displacement = parse_boundary_expressions(displacement_text, dim, constants,
                                                "Boundary conditions/Displacement");
      do_nothing = parse_boundary_list(do_nothing_text, "Boundary conditions/Do-nothing outflow");
      if (backflow_beta > 0 && do_nothing.empty())
        throw ParameterError("Boundary conditions/Backflow stabilization",
                             "acts on the do-nothing boundaries, and there are none");
      robin_support.clear();
      const std::string robin = "Boundary conditions/Robin support";
      for (const auto &item : parse_boundary_items(robin_support_text, robin, "boundary: k_s, c_s"))
        {
          const auto values = parse_doubles(item.rest, robin);
          if (values.size() != 2)
            throw ParameterError(robin, "item '" + item.item + "' needs two numbers, k_s "
                                        "[Pa/m] and c_s [Pa s/m]");
          if (!(values[0] >= 0) || !(values[1] >= 0) || values[0] + values[1] == 0)
            throw ParameterError(robin, "item '" + item.item + "': k_s and c_s must be >= 0, "
                                        "and not both 0");
          robin_support.push_back({item.boundary_id, values[0], values[1]});
        }
      windkessel.clear();
      const std::string rcr = "Boundary conditions/Windkessel";
      for (const auto &item :
           parse_boundary_items(windkessel_text, rcr, "boundary: R_p, C, R_d, P_ref[, P_0]"))
        {
          const auto values = parse_doubles(item.rest, rcr);
          if (values.size() != 4 && values.size() != 5)
            throw ParameterError(rcr, "item '" + item.item + "' needs four or five numbers: "
                                      "R_p, C, R_d, P_ref[, P_0]");
          for (const double x : values)
            if (!std::isfinite(x))
              throw ParameterError(rcr, "item '" + item.item + "' has a number that is not finite");
          if (!(values[0] >= 0))
            throw ParameterError(rcr, "item '" + item.item + "': the proximal resistance R_p "
                                      "must be >= 0");
          if (!(values[1] > 0))
            throw ParameterError(rcr, "item '" + item.item + "': the compliance C must be > 0");
          if (!(values[2] > 0))
            throw ParameterError(rcr, "item '" + item.item + "': the distal resistance R_d "
                                      "must be > 0");
          windkessel.push_back({item.boundary_id, values[0], values[1], values[2], values[3],
                                values.size() == 5 ? values[4] : values[3]});
        }
      for (const auto &outlet : windkessel)
        if (std::find(do_nothing.begin(), do_nothing.end(), outlet.boundary_id) == do_nothing.end())
          throw ParameterError(rcr, "boundary " + std::to_string(outlet.boundary_id) +
                                      " is not an outlet: a Windkessel acts on a boundary listed "
                                      "in Boundary conditions/Do-nothing outflow");
      for (const auto &support : robin_support)
        for (const auto &u : displacement)
          if (u.boundary_id == support.boundary_id)
            throw ParameterError("Boundary conditions/Robin support",
                                 "boundary " + std::to_string(support.boundary_id) +
                                   " also has a Dirichlet displacement");
      for (const auto b : do_nothing)
        for (const auto &v : velocity)
          if (v.boundary_id == b)
            throw ParameterError("Boundary conditions/Do-nothing outflow",
                                 "boundary " + std::to_string(b) +
                                   " also has a Dirichlet velocity");
    }

    // ------------------------------------------------------------------ Time
    namespace
    {
      const Subsection<Time> &
      time_entries()
      {
        static const Subsection<Time> entries(
          "Time",
          {
            {"Steady", &Time::steady, "true", Patterns::Bool(),
             "true: solve the steady equations directly with Newton (CSM1/2, CFD1/2, "
             "FSI1); false: time-stepping with the theta scheme."},
            {"End time", &Time::end_time, "1", Patterns::Double(0),
             "Final time T [s]."},
            {"Time step", &Time::time_step, "1e-3", Patterns::Double(0),
             "Time step Delta t [s]."},
            {"Scheme", &Time::scheme,
             "shifted Crank-Nicolson",
             Patterns::Selection("shifted Crank-Nicolson|Crank-Nicolson|backward Euler|theta"),
             "One-step theta scheme: shifted CN (theta = 1/2 + Delta t/s, second "
             "order, slightly damped), CN (theta = 1/2), backward Euler (theta = 1), "
             "or theta (the value below)."},
            {"Theta", &Time::theta, "0.5", Patterns::Double(0.5, 1),
             "theta for Scheme = theta [1]."},
            // rupture branch: time-step cuts
            {"Step cut factor", &Time::step_cut_factor, "0.5", Patterns::Double(),
             "When Newton fails, the time step is retried with Delta t times this "
             "factor, in (0, 1), repeatedly; the cut steps fill the normal step, "
             "after which the run continues with the normal Delta t [1]."},
            {"Minimum time step", &Time::minimum_time_step, "1e-5", Patterns::Double(),
             "Floor of the cut time step [s], positive: when a cut would go below "
             "it, the run stops (Newton failure). A floor >= Time step disables "
             "the cuts; with Adaptive, the smallest step, at most Time step."},
            {"Adaptive", &Time::adaptive, "false", Patterns::Bool(),
             "true: the step size follows an estimate of the local error of each "
             "step (the theta step against the quadratic extrapolation of the three "
             "levels before it), Time step being the first; steps land on "
             "the output times, End time and the times the failure front reaches a "
             "cell centre. false: fixed steps of Time step."},
            {"Velocity tolerance", &Time::velocity_tolerance, "1e-3", Patterns::Double(),
             "Adaptive: the local error a step may make in any velocity DoF [m/s], "
             "positive."},
            {"Displacement tolerance", &Time::displacement_tolerance, "1e-6", Patterns::Double(),
             "Adaptive: the local error a step may make in any displacement DoF "
             "[m], positive."},
            {"Maximum time step", &Time::maximum_time_step, "1e-2", Patterns::Double(),
             "Adaptive: the largest step [s], at least Minimum time step."},
            {"Safety factor", &Time::safety_factor, "0.9", Patterns::Double(),
             "Adaptive: the next step is this times the size that would make the "
             "error estimate equal to the tolerance, in (0, 1) [1]."},
            {"Maximum step growth", &Time::maximum_step_growth, "2", Patterns::Double(),
             "Adaptive: the next step is at most this times the last, > 1 [1]."},
            {"Initial state", &Time::initial_state, "", Patterns::Anything(),
             "Empty: the run starts at rest at t = 0. Otherwise the checkpoint.bin of "
             "another run of the same case to start from, at the time it was written "
             "[path]: a run on a mesh with more Global refinements starts from that "
             "state interpolated (exactly but next to curved boundaries: the spaces are "
             "nested), one with another "
             "Time step goes on with its own. Every other entry but End time, Output, "
             "Newton and Linear solver must be the same; with failure zones, the "
             "mesh too. The first table row is the state it starts from."},
          });
        return entries;
      }
    } // namespace

    void
    Time::declare_parameters(ParameterHandler &prm)
    {
      time_entries().declare(prm);
    }

    void
    Time::parse_parameters(ParameterHandler &prm)
    {
      time_entries().read(prm, *this);
      initial_state = Utilities::trim(initial_state);
      if (adaptive)
        {
          if (steady)
            throw ParameterError("Time/Adaptive", "only a transient run (Steady = false) has "
                                                  "time steps to adapt");
          // The error estimate and the step-size law are those of a second-order step,
          // theta = 1/2 + O(dt) (fsi_adaptive.cc); a first-order scheme's error is O(dt^2).
          if (scheme == "backward Euler" || (scheme == "theta" && theta != 0.5))
            throw ParameterError("Time/Scheme",
                                 "'" + scheme + (scheme == "theta" ? " = " + std::to_string(theta) : std::string()) +
                                   "' is first order, and Time/Adaptive estimates the error of "
                                   "a second-order step: use Crank-Nicolson or shifted "
                                   "Crank-Nicolson, or Adaptive = false");
          require_positive(velocity_tolerance, "Time/Velocity tolerance");
          require_positive(displacement_tolerance, "Time/Displacement tolerance");
          require_fraction(safety_factor, "Time/Safety factor");
          if (!(maximum_step_growth > 1))
            throw ParameterError("Time/Maximum step growth",
                                 "must be > 1, got " + std::to_string(maximum_step_growth));
        }
      if (!initial_state.empty())
        {
          if (steady)
            throw ParameterError("Time/Initial state",
                                 "only a transient run (Steady = false) starts from a checkpoint");
          if (!std::ifstream(initial_state))
            throw ParameterError("Time/Initial state", "cannot read '" + initial_state + "'");
        }
      if (!steady)
        require_positive(time_step, "Time/Time step");
      // rupture branch: a cut must shrink the step, and the floor must be a time step
      require_fraction(step_cut_factor, "Time/Step cut factor");
      require_positive(minimum_time_step, "Time/Minimum time step");
      // with Adaptive, Time step is the first step, which the control keeps above the floor
      if (adaptive && !steady && !(minimum_time_step <= time_step))
        throw ParameterError("Time/Minimum time step",
                             "with Adaptive = true, must be at most Time/Time step = " +
                               std::to_string(time_step) +
                               " s (the first step, which the floor would replace), got " +
                               std::to_string(minimum_time_step));
      if (adaptive && !(maximum_time_step >= minimum_time_step))
        throw ParameterError("Time/Maximum time step",
                             "must be at least Time/Minimum time step = " +
                               std::to_string(minimum_time_step) + " s, got " +
                               std::to_string(maximum_time_step));
    }

    double
    Time::theta_for(const double dt) const
    {
      if (scheme == "shifted Crank-Nicolson")
        return std::min(1.0, 0.5 + dt); // dt in seconds, as in the shifted CN literature
      if (scheme == "Crank-Nicolson")
        return 0.5;
      if (scheme == "backward Euler")
        return 1.0;
      return theta;
    }

    unsigned int
    Time::n_steps() const
    {
      return static_cast<unsigned int>(std::ceil(end_time / time_step - 1e-9));
    }

    // ------------------------------------------------------------------ Newton
    namespace
    {
      const Subsection<Newton> &
      newton_entries()
      {
        static const Subsection<Newton> entries(
          "Newton",
          {
            {"Max iterations", &Newton::max_iterations, "30", Patterns::Integer(1),
             "Newton iterations per solve before it counts as not converged [1]."},
            {"Absolute tolerance", &Newton::absolute_tolerance, "1e-12", Patterns::Double(0),
             "Converged when the l2 norm of the residual (the rows of the weak form: "
             "N/m for momentum in 2D, m^2/s for the kinematic rows) drops below this."},
            {"Relative tolerance", &Newton::relative_tolerance, "1e-9", Patterns::Double(0),
             "... or below this times the initial residual norm [1]."},
            {"Update tolerance", &Newton::update_tolerance, "1e-10", Patterns::Double(0),
             "... or when the Newton update changes no unknown by more than this "
             "times the largest unknown (max norms) [1]."},
            {"Round-off floor", &Newton::round_off_floor, "1e-4", Patterns::Double(0, 1),
             "... or when a Newton step with a fresh Jacobian no longer decreases "
             "a residual that has already fallen below this times the initial "
             "residual norm [1]: with the exact Jacobian the Newton direction "
             "descends unless round-off dominates, so the iterate is at the floor "
             "of what the residual can resolve (0: never)."},
            {"Max line search steps", &Newton::max_line_search_steps, "8", Patterns::Integer(0),
             "Backtracking halvings of the Newton step while the residual does not "
             "decrease [1]."},
            {"Natural monotonicity test", &Newton::natural_monotonicity, "false", Patterns::Bool(),
             "Also accept a line-search step s whose simplified Newton correction "
             "is small, |J^-1 R(x - s dx)| <= (1 - s/4) |dx| (Deuflhard), when the "
             "residual norm does not decrease. For slender solids (CSM2), where "
             "|R| rises along good steps; costs one back-substitution per trial."},
            {"Reuse Jacobian", &Newton::reuse_jacobian, "true", Patterns::Bool(),
             "Keep the factorized Jacobian while the residual contracts well "
             "(across iterations and time steps); false is full Newton."},
            {"Reuse contraction", &Newton::reuse_contraction, "0.3", Patterns::Double(0, 1),
             "Rebuild the Jacobian when |R_new|/|R_old| exceeds this [1]. A "
             "Jacobian (assembly and factorization) costs about 15 residual "
             "iterations with an old one; on the dissection case 0.2 to 0.5 take "
             "the least time, 0.1 rebuilds twice as often for 12 % more."},
            {"Divergence limit", &Newton::divergence_limit, "1e6", Patterns::Double(1),
             "Give up when the residual grows beyond this times the initial one [1]."},
          });
        return entries;
      }
    } // namespace

    void
    Newton::declare_parameters(ParameterHandler &prm)
    {
      newton_entries().declare(prm);
    }

    void
    Newton::parse_parameters(ParameterHandler &prm)
    {
      newton_entries().read(prm, *this);
    }

    // ------------------------------------------------------------------ Linear solver
    namespace
    {
      const Subsection<LinearSolver> &
      linear_solver_entries()
      {
        static const Subsection<LinearSolver> entries(
          "Linear solver",
          {
            {"Solver", &LinearSolver::solver,
             "MUMPS", Patterns::Selection("MUMPS|UMFPACK|KLU|FGMRES"),
             "Sparse direct solver: MUMPS (Trilinos Amesos; on any number of MPI "
             "processes), UMFPACK (deal.II), KLU (Trilinos Amesos, slow); or FGMRES, "
             "flexible GMRES with the block preconditioner of fsi_iterative.cc "
             "(algebraic multigrid on the lumen's velocity, displacement and the "
             "pressure, a direct solve on the wall's), for meshes too large to "
             "factorise whole."},
            {"Tolerance", &LinearSolver::tolerance, "1e-8", Patterns::Double(0, 1),
             "FGMRES: a linear solve ends when |b - A x| <= this |b| [1]."},
            {"Block solves", &LinearSolver::block_solves, "AMG", Patterns::Selection("AMG|MUMPS"),
             "FGMRES: how the preconditioner inverts each block (displacement, the "
             "velocity's and the pressure's Schur complements): AMG, AMG V-cycles "
             "(Trilinos ML) on the pressure (Pressure V-cycles, Pressure coarse space) "
             "and one on the lumen's velocity and displacement, a MUMPS factorization of the wall's (the solid cells') "
             "velocity and displacement blocks; or MUMPS, a factorization of every "
             "block, which measures the block structure alone."},
            {"Pressure Schur complement", &LinearSolver::pressure_schur, "LSC",
             Patterns::Selection("SIMPLE|LSC"),
             "FGMRES: the pressure Schur complement's approximate inverse: LSC, the "
             "least-squares commutator L^-1 (A_pp - A_pv Q^-1 S_v Q^-1 A_vp) L^-1, two "
             "applications of L^-1 with L = A_pp - A_pv Q^-1 A_vp and Q = diag(S_v); or "
             "SIMPLE, L^-1 alone, which grows about 1.5 times per refinement even with "
             "exact blocks (fsi_iterative.cc)."},
            {"Pressure V-cycles", &LinearSolver::pressure_cycles, "1", Patterns::Integer(1, 10),
             "FGMRES with Block solves = AMG: AMG V-cycles of the discontinuous pressure in "
             "each application of L^-1, before and after the Q1 correction [1]."},
            {"Pressure coarse space", &LinearSolver::pressure_coarse_space, "Q1",
             Patterns::Selection("none|Q1"),
             "FGMRES with Block solves = AMG: Q1, L^-1 in two levels: the AMG of the "
             "discontinuous pressure, a correction from the continuous Q1 pressures on "
             "the same cells (P^T L P by AMG, P the L2 projection of Q1 onto each cell's "
             "pressure basis), and that AMG again; or none, that AMG alone, whose error in "
             "the smooth pressures grows as the mesh is refined (fsi_iterative.cc)."},
            {"Inner tolerance", &LinearSolver::inner_tolerance, "0", Patterns::Double(0, 1),
             "FGMRES with Block solves = AMG: 0, one application of each AMG block's "
             "inverse (the lumen's velocity and displacement, L of the pressure) per use; "
             "above 0, GMRES on that block preconditioned by its AMG, to |b - A x| <= this "
             "|b| or Inner iterations, which makes the outer FGMRES iterations those of "
             "nearly exact blocks at the cost of the inner ones [1]."},
            {"Inner iterations", &LinearSolver::inner_iterations, "30", Patterns::Integer(1),
             "FGMRES with Inner tolerance > 0: GMRES iterations of one inner solve at most "
             "[1]; what it reached by then is used."},
            {"Max iterations", &LinearSolver::max_iterations, "1000", Patterns::Integer(1),
             "FGMRES: iterations of one linear solve at most [1]; Newton judges "
             "the direction a solve that reaches them gives."},
            {"Restart length", &LinearSolver::restart_length, "100", Patterns::Integer(1),
             "FGMRES: the Krylov vectors kept before it restarts, m of FGMRES(m) [1]. "
             "Each holds two vectors of the system's size (16 bytes per DoF; up to 1.6 "
             "kB per DoF at 100); a solve that needs more iterations than this restarts and "
             "loses what its vectors held, and converges more slowly after it."},
            {"Reuse analysis", &LinearSolver::reuse_analysis, "true", Patterns::Bool(),
             "MUMPS and KLU: keep the symbolic analysis (fill-reducing ordering, "
             "elimination tree) of the first factorization for every later "
             "Jacobian, which has the same sparsity pattern; false redoes it for "
             "each one (same factors, more time)."},
            {"BLAS threads", &LinearSolver::blas_threads, "1", Patterns::Integer(0),
             "Threads of OpenBLAS (the dense kernels of MUMPS's factorization) [1]; "
             "0 leaves them as OPENBLAS_NUM_THREADS says. The fronts of a 2D case "
             "are too small to gain from more, and idle OpenBLAS threads spin and "
             "take the cores from the assembly threads (Output/Threads)."},
            {"Iterative refinement", &LinearSolver::iterative_refinement, "false",
             Patterns::Bool(),
             "MUMPS, UMFPACK and KLU: after a solve with a Jacobian just built, "
             "back-substitutions with the residual |b - A x| until it no longer "
             "halves (at most 4). The direct solves reach |b - A x| ~ 1e-11 |b| "
             "without it on the shipped scenes, and Newton, which reuses old "
             "Jacobians, needs far less; each refinement costs a back-substitution "
             "and two products with the matrix, about 3 back-substitutions."},
          });
        return entries;
      }
    } // namespace

    void
    LinearSolver::declare_parameters(ParameterHandler &prm)
    {
      linear_solver_entries().declare(prm);
    }

    void
    LinearSolver::parse_parameters(ParameterHandler &prm)
    {
      linear_solver_entries().read(prm, *this);
    }

    // ------------------------------------------------------------------ Output
    namespace
    {
      const Subsection<Output> &
      output_entries()
      {
        static const Subsection<Output> entries(
          "Output",
          {
            {"Directory", &Output::directory, "output", Patterns::Anything(),
             "Folder for used_parameters.prm, statistics.txt, snapshots (created)."},
            {"Output times", &Output::output_times_text, "", Patterns::Anything(),
             "Comma-separated times [s] at which to write PVD/VTU snapshots (the step "
             "nearest each). Steady runs write their solution if 'Write snapshots'."},
            {"Write snapshots", &Output::write_snapshots, "true", Patterns::Bool(),
             "Write VTU snapshots at all (false: only the table)."},
            {"Probe points", &Output::probe_points_text, "", Patterns::Anything(),
             "Reference points [m] whose displacement [m] goes into the table, "
             "'x1, y1; x2, y2', e.g. Turek-Hron point A '0.6, 0.2'."},
            {"Force boundaries", &Output::force_boundaries_text, "", Patterns::Anything(),
             "Boundaries (names/ids) on which the fluid force [N/m in 2D] is "
             "integrated, e.g. 'cylinder'."},
            {"Force materials", &Output::force_materials_text, "", Patterns::Anything(),
             "Solid materials whose wetted surface is added to the force, e.g. 'bar'."},
            {"Threads", &Output::threads, "2", Patterns::Integer(1),
             "Threads for assembly [1]."},
            {"Verbose", &Output::verbose, "true", Patterns::Bool(),
             "Print Newton iterations."},
            {"Progress interval", &Output::progress_interval, "10", Patterns::Double(0),
             "Wall time [s] between two progress lines (simulated time of End "
             "time, steps, wall time per step, Newton iterations per step, "
             "time-step cuts, the time still to go), printed whatever Verbose "
             "says; 0: one line per step."},
            {"Checkpoint interval", &Output::checkpoint_interval, "100", Patterns::Integer(0),
             "Write the state to checkpoint.bin in the output directory every this "
             "many time steps [1] (0: never); 'aortic_solver case.prm --restart' "
             "continues from it exactly as if never interrupted."},
            {"Energy balance", &Output::energy_balance, "false", Patterns::Bool(),
             "true: the per-step table gets the energy terms of the state: "
             "kinetic and elastic (strain, foundation, support springs) energy "
             "[J/m in 2D, J in 3D], the dissipation rate (viscous, wall and "
             "support dashpots) and the power through the open boundaries, the "
             "Dirichlet-velocity ones (the inlet) and the do-nothing ones (the "
             "outlets), (sigma n) . v - rho/2 |v|^2 v . n [W/m in 2D, W in 3D]."},
          });
        return entries;
      }
    } // namespace

    void
    Output::declare_parameters(ParameterHandler &prm)
    {
      output_entries().declare(prm);
    }

    void
    Output::parse_parameters(ParameterHandler &prm, const unsigned int dim)
    {
      output_entries().read(prm, *this);
      output_times = parse_doubles(output_times_text, "Output/Output times");
      probe_points.clear();
      for (const auto &item : split_top_level(probe_points_text, ';'))
        {
          probe_points.push_back(parse_doubles(item, "Output/Probe points"));
          if (probe_points.back().size() != dim)
            throw ParameterError("Output/Probe points",
                                 "point '" + item + "' needs " + std::to_string(dim) +
                                   " coordinates");
        }
      force_boundaries = parse_boundary_list(force_boundaries_text, "Output/Force boundaries");
      force_materials  = parse_material_list(force_materials_text, "Output/Force materials");
      if (directory.empty())
        throw ParameterError("Output/Directory", "must not be empty");
    }

    // ------------------------------------------------------------------ All
    void
    All::declare_parameters(ParameterHandler &prm)
    {
      Mesh::declare_parameters(prm);
      FiniteElements::declare_parameters(prm);
      Fluid::declare_parameters(prm);
      Solid::declare_parameters(prm);
      Inactive::declare_parameters(prm);
      MeshMotion::declare_parameters(prm);
      BoundaryConditions::declare_parameters(prm);
      Time::declare_parameters(prm);
      Newton::declare_parameters(prm);
      LinearSolver::declare_parameters(prm);
      Output::declare_parameters(prm);
      Rupture::declare_parameters(prm); // rupture branch
    }

    void
    All::parse_parameters(ParameterHandler &prm, const unsigned int dim)
    {
      mesh.parse_parameters(prm);
      fe.parse_parameters(prm);
      fluid.parse_parameters(prm);
      solid.parse_parameters(prm);
      inactive.parse_parameters(prm);
      mesh_motion.parse_parameters(prm);
      bc.parse_parameters(prm, dim);
      time.parse_parameters(prm);
      newton.parse_parameters(prm);
      linear_solver.parse_parameters(prm);
      output.parse_parameters(prm, dim);

      for (const auto &[body, entry] :
           {std::make_pair(&fluid.body_force, "Fluid/Body force"),
            std::make_pair(&solid.body_force, "Solid/Body force")})
        {
          if (body->size() == 1 && Utilities::trim(body->front()) == "0")
            body->assign(dim, "0"); // no body force, in any dimension
          check_expression(*body, dim, bc.constants, entry);
        }
      rupture.parse_parameters(prm, dim, bc.constants, solid, fluid, time.steady); // rupture branch
      for (const auto m : fluid.material_ids)
        for (const auto s : solid.material_ids)
          if (m == s)
            throw ParameterError("Solid/Material ids", "material " + std::to_string(m) +
                                                          " is also listed as fluid");
      for (const auto m : inactive.material_ids)
        for (const auto &list : {fluid.material_ids, solid.material_ids})
          if (std::find(list.begin(), list.end(), m) != list.end())
            throw ParameterError("Inactive cells/Material ids",
                                 "material " + std::to_string(m) + " is also fluid or solid");
      // A transient run takes ceil(End time / Time step) steps of Time step (the last ends on
      // or just after End time); a snapshot is written at the step nearest each output time.
      if (!time.steady)
        {
          require_positive(time.end_time, "Time/End time");
          if (time.time_step > time.end_time)
            throw ParameterError("Time/Time step", "Delta t = " + format_number(time.time_step) +
                                                     " s is longer than Time/End time = " +
                                                     format_number(time.end_time) + " s");
          // A time past the end is kept for a run that is to be extended (a restart needs the
          // same list of output times), but said; one before the start is never reached.
          for (const double t : output.output_times)
            if (!(t >= 0.))
              throw ParameterError("Output/Output times",
                                   "t = " + format_number(t) + " s lies before the start, t = 0");
            else if (t > time.end_time * (1. + 1e-12))
              std::cerr << "Warning: Output/Output times: t = " << format_number(t)
                        << " s lies past Time/End time = " << format_number(time.end_time)
                        << " s: no snapshot of it unless the run is extended (--restart with a "
                           "later End time)"
                        << std::endl;
        }
      if (mesh.spherical_manifold_boundaries.size() > 0 &&
          mesh.spherical_manifold_center.size() != dim)
        throw ParameterError("Mesh/Spherical manifold center",
                             "needs " + std::to_string(dim) + " coordinates");
    }
  } // namespace parameters

  namespace
  {
    // Declare every entry, read the input, apply the overrides: the text level, which does
    // not depend on the dimension.
    void
    read_entries(std::istream &in, const std::string &name, const bool json,
                 ParameterHandler &prm, const std::vector<std::string> &overrides)
    {
      parameters::All::declare_parameters(prm);
      try
        {
          if (json)
            prm.parse_input_from_json(in, false);
          else
            prm.parse_input(in, name, "", false);
        }
      catch (const ExceptionBase &e)
        {
          // deal.II's message names the line and the offending entry/pattern.
          std::ostringstream msg;
          e.print_info(msg);
          throw ParameterError(name, Utilities::trim(msg.str()));
        }
      for (const auto &o : overrides)
        {
          const auto eq    = o.find('=');
          const auto slash = o.rfind('/', eq);
          if (eq == std::string::npos || slash == std::string::npos)
            throw ParameterError(o, "an override must read 'Subsection/Entry=value'");
          const auto path  = Utilities::split_string_list(o.substr(0, slash), '/');
          const auto entry = Utilities::trim(o.substr(slash + 1, eq - slash - 1));
          try
            {
              for (const auto &sub : path)
                prm.enter_subsection(sub);
              prm.set(entry, Utilities::trim(o.substr(eq + 1)));
              for (unsigned int i = 0; i < path.size(); ++i)
                prm.leave_subsection();
            }
          catch (const ExceptionBase &e)
            {
              std::ostringstream msg;
              e.print_info(msg);
              throw ParameterError(o.substr(0, eq), Utilities::trim(msg.str()));
            }
        }
    }

    std::ifstream
    open_parameter_file(const std::string &file)
    {
      std::ifstream in(file);
      if (!in)
        throw ParameterError(file, "cannot open the parameter file");
      return in;
    }

    bool
    is_json(const std::string &file)
    {
      return file.size() > 5 && file.substr(file.size() - 5) == ".json";
    }

    parameters::All
    parse_stream(std::istream &in, const std::string &name, const bool json, const unsigned int dim,
                 ParameterHandler &prm, const std::vector<std::string> &overrides)
    {
      read_entries(in, name, json, prm, overrides);
      parameters::All all;
      all.parse_parameters(prm, dim);
      return all;
    }
  } // namespace

  std::string
  read_mesh_file_entry(const std::string &file, const std::vector<std::string> &overrides)
  {
    std::ifstream    in = open_parameter_file(file);
    ParameterHandler prm;
    read_entries(in, file, is_json(file), prm, overrides);
    // The Mesh entries as they are, without the sidecar parse_parameters would read.
    parameters::Mesh mesh;
    parameters::mesh_entries().read(prm, mesh);
    return mesh.file;
  }

  parameters::All
  read_parameters(const std::string &file, const unsigned int dim, ParameterHandler &prm,
                  const std::vector<std::string> &overrides)
  {
    std::ifstream in = open_parameter_file(file);
    return parse_stream(in, file, is_json(file), dim, prm, overrides);
  }

  parameters::All
  read_parameters_from_string(const std::string &text, const unsigned int dim,
                              ParameterHandler &prm)
  {
    std::istringstream in(text);
    return parse_stream(in, "input string", false, dim, prm, {});
  }

  std::string
  restart_fingerprint(const ParameterHandler &prm)
  {
    std::ostringstream all;
    prm.print_parameters(all, ParameterHandler::ShortPRM);
    std::istringstream       lines(all.str());
    std::vector<std::string> path;
    std::string              line, out;
    while (std::getline(lines, line))
      {
        const std::string l = Utilities::trim(line);
        if (l.rfind("subsection ", 0) == 0)
          path.push_back(Utilities::trim(l.substr(11)));
        else if (l == "end" && !path.empty())
          path.pop_back();
        else if (l.rfind("set ", 0) == 0)
          {
            const std::string entry = Utilities::trim(l.substr(4, l.find('=') - 4));
            const std::string top   = path.empty() ? "" : path.front();
            const std::string value = Utilities::trim(l.substr(l.find('=') + 1));
            // The entries that label the table's columns: a restarted run continues the
            // checkpoint's table, so they must be the same (a moved probe would otherwise
            // be written under the old point's columns).
            if (top == "Output" && (entry == "Probe points" || entry == "Force boundaries" ||
                                    entry == "Force materials" || entry == "Energy balance"))
              {
                out += "Output/" + entry + " = " + value + "\n";
                continue;
              }
            // The linear solver may change on a restart, unless it adds or drops the
            // table's column of Krylov iterations.
            if (top == "Linear solver" && entry == "Solver")
              {
                out += "Linear solver/Solver = " +
                       std::string(value == "FGMRES" ?
                                     "FGMRES (a table with linear_iterations[1])" :
                                     "a direct solver (a table without linear_iterations[1])") +
                       "\n";
                continue;
              }
            if (top == "Output" || top == "Newton" || top == "Linear solver" ||
                (path.size() == 1 && top == "Time" && entry == "End time"))
              continue;
            // A run from rest has the fingerprint it had before this entry existed, so that
            // its older checkpoints can still be continued.
            if (path.size() == 1 && top == "Time" && entry == "Initial state" && value.empty())
              continue;
            // Likewise a straight tube, from before a tube could bend.
            if (path.size() == 1 && top == "Mesh" && entry == "Cylindrical manifold bend center" &&
                value.empty())
              continue;
            std::string where;
            for (const auto &p : path)
              where += p + "/";
            out += where + entry + " = " + value + "\n";
          }
      }
    return out;
  }
} // namespace aortic
