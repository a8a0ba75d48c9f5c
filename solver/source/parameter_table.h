// The entries of one subsection of the parameter file as a table, each entry spelled once:
// its name, the member of the subsection's struct it fills, its default, its pattern and its
// documentation. declare_parameters declares the table, parse_parameters reads it into the
// struct, and so --print-parameters (PRM and JSON), used_parameters.prm and the restart
// fingerprint all show what the table says. (Internal to the library: parameters.cc and
// rupture.cc.)
#pragma once

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/patterns.h>

#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace aortic::parameters::internal
{
  /**
   * One entry of a subsection whose struct is S.
   *
   * The default is the text written here, not one printed from the member as
   * ParameterHandler::add_parameter would print it: deal.II prints a double with the 6
   * significant digits of std::ostream, so "1e-3" would become "0.001" and "1.4e6"
   * "1.4e+06". That would change --print-parameters and used_parameters.prm, and with them
   * the restart fingerprint, which compares the printed values: a checkpoint written before
   * would be refused.
   *
   * Entries whose text parse_parameters must still convert and check (lists of boundaries
   * or materials, boundary items, expressions, selections that become a flag) fill a
   * std::string member; parse_parameters converts it in the order it checks everything
   * else, so that of two bad entries the same one is named as before.
   */
  template <class S>
  struct Entry
  {
    using Member = std::variant<double S::*, unsigned int S::*, bool S::*, std::string S::*>;

    Entry(std::string name, const Member member, std::string default_value,
          const dealii::Patterns::PatternBase &pattern, std::string documentation)
      : name(std::move(name))
      , member(member)
      , default_value(std::move(default_value))
      , pattern(pattern.clone())
      , documentation(std::move(documentation))
    {}

    std::string                                          name;
    Member                                               member;
    std::string                                          default_value;
    std::shared_ptr<const dealii::Patterns::PatternBase> pattern;
    std::string                                          documentation;
  };

  template <class S>
  class Subsection
  {
  public:
    /** @p entries in the order they are declared (the order of the JSON patterns' indices). */
    Subsection(std::string name, std::vector<Entry<S>> entries)
      : name(std::move(name))
      , entries(std::move(entries))
    {
      // An entry declared twice would silently replace the first, and a member filled twice
      // would take whichever comes last: both are typos in a table.
      std::set<std::string> names;
      for (std::size_t i = 0; i < this->entries.size(); ++i)
        {
          const auto unsigned_member = std::get_if<unsigned int S::*>(&this->entries[i].member);
          // get_integer's long becomes unsigned: the pattern must keep it non-negative.
          if (unsigned_member && this->entries[i].pattern->match("-1"))
            throw std::logic_error("parameter table " + this->name + ": entry '" +
                                   this->entries[i].name +
                                   "' fills an unsigned member but admits negative values");
          if (!names.insert(this->entries[i].name).second)
            throw std::logic_error("parameter table " + this->name + ": entry '" +
                                   this->entries[i].name + "' appears twice");
          for (std::size_t j = 0; j < i; ++j)
            if (this->entries[j].member == this->entries[i].member)
              throw std::logic_error("parameter table " + this->name + ": entries '" +
                                     this->entries[j].name + "' and '" +
                                     this->entries[i].name + "' fill the same member");
        }
    }

    void
    declare(dealii::ParameterHandler &prm) const
    {
      prm.enter_subsection(name);
      for (const auto &e : entries)
        prm.declare_entry(e.name, e.default_value, *e.pattern, e.documentation);
      prm.leave_subsection();
    }

    /** Every member of @p s from its entry. The input's values matched their patterns when
     *  they were read, so this does not throw; it reads each as the get_* of its type. */
    void
    read(dealii::ParameterHandler &prm, S &s) const
    {
      prm.enter_subsection(name);
      for (const auto &e : entries)
        std::visit([&](const auto member) { get(prm, e.name, s.*member); }, e.member);
      prm.leave_subsection();
    }

    /** Set the entry that fills @p member to @p text (the member itself is left alone):
     *  for what parse_parameters found elsewhere, e.g. in the mesh's sidecar, so that
     *  used_parameters.prm and the restart fingerprint say what was used. */
    template <class T>
    void
    write_back(dealii::ParameterHandler &prm, T S::*const member, const std::string &text) const
    {
      prm.enter_subsection(name);
      prm.set(name_of(member), text);
      prm.leave_subsection();
    }

    /** The name of the entry that fills @p member. */
    template <class T>
    const std::string &
    name_of(T S::*const member) const
    {
      for (const auto &e : entries)
        if (const auto m = std::get_if<T S::*>(&e.member); m && *m == member)
          return e.name;
      throw std::logic_error("parameter table " + name + ": no entry fills this member");
    }

  private:
    static void
    get(const dealii::ParameterHandler &prm, const std::string &entry, double &value)
    {
      value = prm.get_double(entry);
    }
    static void
    get(const dealii::ParameterHandler &prm, const std::string &entry, unsigned int &value)
    {
      // Non-negative: the constructor checked the pattern.
      value = static_cast<unsigned int>(prm.get_integer(entry));
    }
    static void
    get(const dealii::ParameterHandler &prm, const std::string &entry, bool &value)
    {
      value = prm.get_bool(entry);
    }
    static void
    get(const dealii::ParameterHandler &prm, const std::string &entry, std::string &value)
    {
      value = prm.get(entry);
    }

    std::string           name;
    std::vector<Entry<S>> entries;
  };
} // namespace aortic::parameters::internal
