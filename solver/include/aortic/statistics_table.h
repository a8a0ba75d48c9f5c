// Reading the solver's per-step table (statistics.txt: one header line of "name[unit]"
// columns, then one whitespace-separated row per step), the one C++ reader of it: the
// benchmark program and the tests use it.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace aortic
{
  /** Every column of a per-step table, by its header name ("time[s]", "drag[N/m]", ...). */
  using StatisticsTable = std::map<std::string, std::vector<double>>;

  inline StatisticsTable
  read_statistics_table(const std::filesystem::path &file)
  {
    std::ifstream table(file);
    if (!table)
      throw std::runtime_error("cannot read " + file.string());
    std::string header;
    std::getline(table, header);
    std::vector<std::string> columns;
    {
      std::istringstream in(header);
      for (std::string c; in >> c;)
        columns.push_back(c);
    }
    StatisticsTable data;
    for (const auto &c : columns)
      data[c];
    std::string line;
    while (std::getline(table, line))
      {
        // Token by token with std::strtod: the table writes "nan" (min det F of the fluid in
        // a case without fluid), which operator>> does not read (it would fail the stream and
        // zero every later column), and subnormal numbers (a probe's 1e-310 m on a rigid
        // body), on which std::stod throws.
        std::istringstream in(line);
        std::string        token;
        for (const auto &c : columns)
          {
            if (!(in >> token))
              throw std::runtime_error(file.string() + ": a row with fewer columns than the header");
            char        *end   = nullptr;
            const double value = std::strtod(token.c_str(), &end);
            if (end == token.c_str() || *end != '\0')
              throw std::runtime_error(file.string() + ": '" + token + "' in column " + c +
                                       " is not a number");
            data[c].push_back(value);
          }
      }
    return data;
  }

  /** The column of @p table whose name, without its unit, is @p name ("v_max" for
   *  "v_max[m/s]"). Throws if there is none. */
  inline const std::vector<double> &
  table_column(const StatisticsTable &table, const std::string &name)
  {
    for (const auto &[header, values] : table)
      if (header.substr(0, header.find('[')) == name)
        return values;
    throw std::runtime_error("the table has no column " + name);
  }
} // namespace aortic
