// An enum's values and their names in one table, which to_string and the
// parse_* functions both read, so a value and its name are written once.
#pragma once

#include <cstddef>
#include <optional>
#include <string_view>

namespace pv {

template <class E>
struct EnumName {
  E value;
  const char* name;
};

// The name of `e` in `table` ("?" for a value the table lacks).
template <class E, size_t N>
constexpr const char* name_in(const EnumName<E> (&table)[N], E e) {
  for (const EnumName<E>& n : table)
    if (n.value == e) return n.name;
  return "?";
}

// The value named `s` in `table`, if any (names are matched exactly).
template <class E, size_t N>
constexpr std::optional<E> value_named(const EnumName<E> (&table)[N], std::string_view s) {
  for (const EnumName<E>& n : table)
    if (s == n.name) return n.value;
  return std::nullopt;
}

}  // namespace pv
