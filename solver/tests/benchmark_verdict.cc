// The verdict of the benchmark table (aortic/benchmark_verdict.h) on rows as measured
// (FSI3 on levels 1 and 2, CFD1 on levels 0 and 1) against the targets and reference values
// kept in solver/cases/turek_hron/, so that the verdicts checked are the ones a user reads:
//  - FSI3 is judged against the refined Featflow values, from level 2 on: level 1's drag
//    amplitude (25.98 N/m, -6.3 % of 27.74) is shown but not judged, level 2's (27.285 N/m,
//    -1.6 %) is met, though it is +20 % of the 2006 value 22.66;
//  - a mean near zero (the lift's 2.038 against 2.5 N/m, a swing of 154 N/m) is judged
//    relative to the amplitude (-0.30 %), not to itself (-18 %);
//  - CFD1's targets hold from level 1: its level-0 drag (+0.14 % against a 0.1 % target) is
//    not judged, its level-1 drag (+0.07 %) is met, and a drag 0.2 % off on level 1 is not;
//  - a failed run misses; a tightened target turns a met row into a missed one.
//
//   test_benchmark_verdict <case folder>
#include "common.h"

#include <aortic/benchmark_verdict.h>

#include <boost/property_tree/json_parser.hpp>

#include <cmath>

using aortic::benchmark::judge;
using aortic::benchmark::Row;
using aortic::benchmark::Targets;

namespace
{
  /** [mean, amplitude, frequency] of case/quantity in a reference file. */
  std::vector<double>
  triple(const boost::property_tree::ptree &ref, const std::string &c, const std::string &q)
  {
    std::vector<double> out;
    for (const auto &item : ref.get_child("reference").get_child(c).get_child(q))
      out.push_back(item.second.get_value<double>());
    return out;
  }

  /** The mean, amplitude and frequency rows of a periodic quantity as measured. */
  void
  periodic_rows(std::vector<Row> &rows, const std::string &c, const unsigned int level,
                const std::string &q, const std::vector<double> &measured,
                const boost::property_tree::ptree &ref, const boost::property_tree::ptree &refined)
  {
    const auto old = triple(ref, c, q), now = triple(refined, c, q);
    const char *kind[] = {"_mean", "_amplitude", "_frequency"};
    for (unsigned int i = 0; i < 3; ++i)
      {
        Row r;
        r.case_name = c, r.level = level, r.quantity = q + kind[i], r.value = measured[i];
        r.reference = old[i], r.refined = now[i];
        rows.push_back(r);
      }
  }

  const Row &
  find(const std::vector<Row> &rows, const unsigned int level, const std::string &q)
  {
    for (const auto &r : rows)
      if (r.level == level && r.quantity == q)
        return r;
    throw std::runtime_error("no row " + q);
  }
} // namespace

int
main(int argc, char **argv)
{
  if (argc != 2)
    {
      std::cerr << "usage: test_benchmark_verdict solver/cases/turek_hron" << std::endl;
      return 2;
    }
  const std::string folder = argv[1];
  boost::property_tree::ptree ref, refined;
  boost::property_tree::read_json(folder + "/turek_hron_2006.json", ref);
  boost::property_tree::read_json(folder + "/featflow_level4.json", refined);
  Targets targets(folder + "/targets.json");

  // FSI3 as measured on level 1 (10 s from rest) and level 2 (continued from level 1).
  std::vector<Row> fsi3;
  periodic_rows(fsi3, "FSI3", 1, "drag", {458.54, 25.98, 10.919}, ref, refined);
  periodic_rows(fsi3, "FSI3", 1, "lift", {2.038, 149.41, 5.462}, ref, refined);
  periodic_rows(fsi3, "FSI3", 2, "drag", {459.998, 27.285, 11.002}, ref, refined);
  periodic_rows(fsi3, "FSI3", 2, "lift", {2.27, 153.76, 5.475}, ref, refined);
  periodic_rows(fsi3, "FSI3", 2, "ux_A", {-2.846, 2.683, 10.937}, ref, refined);
  auto verdict = [&](const unsigned int level, const std::string &q) {
    return judge(find(fsi3, level, q), fsi3, targets);
  };

  const auto l1_drag = verdict(1, "drag_amplitude");
  CHECK(l1_drag.state == "below level 2", "FSI3 level 1's drag amplitude is shown, not judged");
  CHECK(std::abs(l1_drag.error - (25.98 - 27.74) / 27.74) < 1e-12,
        "and its error is against the refined value (-6.3 %)");
  const auto l2_drag = verdict(2, "drag_amplitude");
  CHECK(l2_drag.state == "met" && l2_drag.against == "refined" && l2_drag.target == 0.05,
        "FSI3 level 2's drag amplitude meets 5 % of the refined value");
  CHECK(std::abs(l2_drag.error + 0.0164) < 1e-4, "at -1.64 %");
  CHECK(std::abs(find(fsi3, 2, "drag_amplitude").value / 22.66 - 1.) > 0.2,
        "where it is 20 % from the 2006 value, which no target judges");
  const auto l2_lift_mean = verdict(2, "lift_mean");
  CHECK(l2_lift_mean.of_amplitude && l2_lift_mean.state == "met",
        "a mean near zero is judged relative to its amplitude");
  CHECK(std::abs(l2_lift_mean.error - (2.27 - 2.5) / 153.91) < 1e-12,
        "(2.27 - 2.5) / 153.91, not / 2.5");
  CHECK(!verdict(2, "drag_mean").of_amplitude, "the drag's mean is judged as itself");
  CHECK(verdict(2, "lift_frequency").state == "met",
        "the lift frequency 5.475 Hz meets 2 % of the refined 5.46 Hz (+3.3 % of 2006's 5.3)");
  for (const std::string q : {"ux_A_mean", "ux_A_amplitude", "ux_A_frequency"})
    CHECK(verdict(2, q).state == "met", "FSI3 level 2 " + q + " meets its target");

  // CFD1's targets hold from level 1.
  std::vector<Row> cfd1(3);
  for (auto &r : cfd1)
    r.case_name = "CFD1", r.quantity = "drag", r.reference = 14.29;
  cfd1[0].level = 0, cfd1[0].value = 14.29 * 1.0014;
  cfd1[1].level = 1, cfd1[1].value = 14.29 * 1.0007;
  cfd1[2].level = 1, cfd1[2].value = 14.29 * 1.002;
  CHECK(judge(cfd1[0], cfd1, targets).state == "below level 1", "CFD1 level 0 is not judged");
  CHECK(judge(cfd1[1], cfd1, targets).state == "met", "CFD1 level 1's drag +0.07 % is met");
  CHECK(judge(cfd1[2], cfd1, targets).missed(), "a drag +0.2 % off on level 1 is NOT met");

  Row failed;
  failed.case_name = "FSI2", failed.level = 1, failed.quantity = "failed";
  CHECK(judge(failed, {failed}, targets).missed(), "a failed run misses its targets");
  Row nan_row = cfd1[1];
  nan_row.value = NAN;
  CHECK(judge(nan_row, {nan_row}, targets).missed(), "a value that is not a number misses");

  Targets one_tightened(folder + "/targets.json");
  one_tightened.set("FSI3", "drag_amplitude", 0.01);
  CHECK(judge(find(fsi3, 2, "drag_amplitude"), fsi3, one_tightened).state == "NOT met",
        "a quantity's own target overrides its '*_amplitude' one");
  CHECK(judge(find(fsi3, 2, "ux_A_amplitude"), fsi3, one_tightened).state == "met",
        "and leaves the other amplitudes to it");
  targets.set("FSI3", "*_amplitude", 0.01);
  CHECK(judge(find(fsi3, 2, "drag_amplitude"), fsi3, targets).state == "NOT met",
        "tightened to 1 %, FSI3 level 2's drag amplitude (-1.64 %) is NOT met");
  bool refused = false;
  try
    {
      Targets bad(folder + "/featflow_level4.json"); // no small_mean_fraction
    }
  catch (const std::exception &)
    {
      refused = true;
    }
  CHECK(refused, "a file that is not a targets file is refused");
  return 0;
}
