// The verdict of the Turek-Hron benchmark table: each row (a case on one mesh level, one
// quantity) against its target, the largest relative error the project claims for it
// (solver/cases/turek_hron/targets.json). This is the one place the rule is written:
// aortic_turek_hron_bench judges its rows with it and writes the verdict into its CSV, which
// the workflow's table only gathers and prints. Header-only, so that a test can check it on
// measured rows.
//
// The rule (targets.json's description says why):
//  - a target is a claim about a resolution: it holds from the case's "from_level" on;
//    coarser rows are printed with their errors (the convergence study), not judged;
//  - a row is judged against the reference its case names in "against": the Turek & Hron
//    (2006) values, or for FSI2 and FSI3 the Featflow group's refined values
//    (featflow_level4.json), since the 2006 frequency pairs contradict drag = 2 x lift
//    frequency and no solution can meet them all;
//  - a periodic mean whose reference is below small_mean_fraction of its amplitude's
//    reference is judged relative to that amplitude (a mean near zero);
//  - a failed run, or a value that is not a number, is not met.
#pragma once

#include <boost/property_tree/json_parser.hpp>
#include <boost/property_tree/ptree.hpp>

#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

namespace aortic::benchmark
{
  /** One row of the table: a quantity of a case on one mesh level. */
  struct Row
  {
    std::string  case_name;
    unsigned int level  = 0;
    unsigned int dofs   = 0;
    double       dt     = 0.; // [s], 0 for a steady case
    double       wall   = 0.; // [s]
    unsigned int newton = 0;  // Newton iterations of the whole run
    std::string  quantity;    // drag, lift [N/m], ux_A, uy_A [mm], or <q>_mean|_amplitude|_frequency
    double       value     = NAN; // unit of the quantity (frequencies in Hz)
    double       reference = NAN; // Turek & Hron (2006)
    double       refined   = NAN; // Featflow level 4 (featflow_level4.json); NaN where none
  };

  /** How a row stands against its target. */
  struct Verdict
  {
    double      target = NAN;   // largest relative error [1]; NaN: no target
    std::string against;        // "2006" or "refined"; empty without a target
    double      error = NAN;    // signed relative error the verdict rests on [1]
    bool        of_amplitude = false; // error relative to the amplitude's reference
    std::string state;          // "met", "NOT met", "failed", "below level N", or ""
    bool
    missed() const
    {
      return state == "NOT met" || state == "failed";
    }
  };

  /** The targets of targets.json. */
  class Targets
  {
  public:
    explicit Targets(const std::string &file)
    {
      boost::property_tree::read_json(file, tree);
      small_mean_fraction = tree.get<double>("small_mean_fraction");
      if (!(small_mean_fraction > 0. && small_mean_fraction < 1.))
        throw std::runtime_error(file + ": small_mean_fraction must lie in (0, 1)");
      for (const auto &[c, of_case] : tree.get_child("relative_error"))
        for (const auto &[q, value] : of_case)
          if (!(value.get_value<double>() > 0.))
            throw std::runtime_error(file + ": relative_error." + c + "." + q +
                                     " must be a positive number");
      for (const auto &[c, against] : tree.get_child("against"))
        if (against.data() != "2006" && against.data() != "refined")
          throw std::runtime_error(file + ": against." + c + " must be \"2006\" or \"refined\"");
    }

    /** The largest relative error of this case's quantity, NaN without one: its own key,
     *  else a '*_suffix' key matching a periodic quantity. */
    double
    target(const std::string &c, const std::string &q) const
    {
      const auto of_case = child("relative_error", c);
      if (!of_case)
        return NAN;
      for (const auto &[key, value] : *of_case)
        if (key == q)
          return value.get_value<double>();
      for (const auto &[key, value] : *of_case)
        if (key.size() > 1 && key[0] == '*' && ends_with(q, key.substr(1)))
          return value.get_value<double>();
      return NAN;
    }

    /** The coarsest mesh level on which the case's targets hold. */
    unsigned int
    from_level(const std::string &c) const
    {
      return tree.get<unsigned int>(boost::property_tree::ptree::path_type("from_level/" + c, '/'),
                                    0);
    }

    /** The reference the case is judged against: "2006" or "refined". */
    std::string
    against(const std::string &c) const
    {
      return tree.get<std::string>(boost::property_tree::ptree::path_type("against/" + c, '/'),
                                   "2006");
    }

    /** The same targets with one tightened (for a test that the table can fail). */
    void
    set(const std::string &c, const std::string &q, const double relative_error)
    {
      tree.put(boost::property_tree::ptree::path_type("relative_error/" + c + "/" + q, '/'),
               relative_error);
    }

    double small_mean_fraction = 0.1;

    static bool
    ends_with(const std::string &s, const std::string &suffix)
    {
      return s.size() >= suffix.size() &&
             s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
    }

  private:
    boost::optional<const boost::property_tree::ptree &>
    child(const std::string &section, const std::string &c) const
    {
      return tree.get_child_optional(boost::property_tree::ptree::path_type(section + "/" + c, '/'));
    }

    boost::property_tree::ptree tree;
  };

  /** The *_amplitude row of a *_mean row (same case and level), or nullptr. */
  inline const Row *
  amplitude_row(const Row &mean, const std::vector<Row> &rows)
  {
    const std::string suffix = "_mean";
    if (mean.quantity.size() <= suffix.size() || !Targets::ends_with(mean.quantity, suffix))
      return nullptr;
    const std::string amplitude =
      mean.quantity.substr(0, mean.quantity.size() - suffix.size()) + "_amplitude";
    for (const auto &r : rows)
      if (r.case_name == mean.case_name && r.level == mean.level && r.quantity == amplitude)
        return &r;
    return nullptr;
  }

  /** Signed relative error of @p value against @p reference, and whether it is relative to
   *  @p amplitude (the amplitude's reference of a mean near zero; NaN for other rows). */
  inline std::pair<double, bool>
  relative_error(const double value, const double reference, const double amplitude,
                 const double small_mean_fraction)
  {
    const bool of_amplitude = std::abs(reference) < small_mean_fraction * std::abs(amplitude);
    return {(value - reference) / std::abs(of_amplitude ? amplitude : reference), of_amplitude};
  }

  /** The verdict of @p row (one of @p rows, which hold its amplitude row). */
  inline Verdict
  judge(const Row &row, const std::vector<Row> &rows, const Targets &targets)
  {
    Verdict v;
    if (row.quantity == "failed") // the run stopped (its log says when and where)
      {
        v.state = "failed";
        return v;
      }
    v.target = targets.target(row.case_name, row.quantity);
    if (std::isnan(v.target))
      return v;
    v.against             = targets.against(row.case_name);
    const Row   *amp      = amplitude_row(row, rows);
    const bool   refined  = v.against == "refined";
    const double ref      = refined ? row.refined : row.reference;
    const double amp_ref  = amp ? (refined ? amp->refined : amp->reference) : NAN;
    std::tie(v.error, v.of_amplitude) =
      relative_error(row.value, ref, amp_ref, targets.small_mean_fraction);
    if (row.level < targets.from_level(row.case_name))
      v.state = "below level " + std::to_string(targets.from_level(row.case_name));
    else
      v.state = std::abs(v.error) <= v.target ? "met" : "NOT met"; // NaN is not met
    return v;
  }

  /** What the printed tables (the bench's and the workflow's) say of a verdict, e.g.
   *  "met (5 % of the amplitude, refined)"; the CSV's verdict_text column. */
  inline std::string
  describe(const Verdict &v)
  {
    if (v.state.empty() || v.state == "failed")
      return v.state == "failed" ? "run failed" : "";
    if (v.state.rfind("below level", 0) == 0)
      return "not judged " + v.state;
    std::ostringstream s;
    s << v.state << " (" << 100 * v.target << " %" << (v.of_amplitude ? " of the amplitude" : "")
      << (v.against == "refined" ? ", refined" : "") << ")";
    return s.str();
  }
} // namespace aortic::benchmark
