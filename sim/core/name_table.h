// Name tables: the words a file uses for the values of an enum, written once per enum as
// a list of (name, value) pairs and looked up both ways with these two functions.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace sepsim {

template <typename E>
using NameTable = std::vector<std::pair<std::string, E>>;

/// The name of `value` in `table`; `missing` when the table does not list it.
template <typename E>
std::string NameOf(const NameTable<E>& table, E value, const char* missing = "?") {
  for (const auto& [name, v] : table)
    if (v == value) return name;
  return missing;
}

/// The value named `name`; false (and *value unchanged) when the table does not list it.
template <typename E>
bool ParseName(const NameTable<E>& table, const std::string& name, E* value) {
  for (const auto& [n, v] : table)
    if (n == name) {
      *value = v;
      return true;
    }
  return false;
}

/// "a, b, c": the names in table order, for messages.
template <typename E>
std::string NameList(const NameTable<E>& table) {
  std::string list;
  for (const auto& [name, v] : table) list += (list.empty() ? "" : ", ") + name;
  return list;
}

}  // namespace sepsim
