// An enum's values and their names in one table, from which to_string,
// parse_enum, the list of names (command-line checks, help, the panel's
// combos) and the list of values all come, so a value and its name are
// written once. An enum takes part by declaring its table next to itself,
// found by argument-dependent lookup:
//   inline constexpr EnumName<Filter> kFilterNames[] = {{Filter::box, "box"}, ...};
//   constexpr std::span<const EnumName<Filter>> enum_names(Filter) { return kFilterNames; }
#pragma once

#include <array>
#include <concepts>
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace pv {

template <class E>
struct EnumName {
  E value;
  const char* name;
};

template <class E>
concept NamedEnum = std::is_enum_v<E> && requires(E e) {
  { enum_names(e) } -> std::convertible_to<std::span<const EnumName<E>>>;
};

// The name of `e` ("?" for a value the table lacks).
template <NamedEnum E>
constexpr const char* to_string(E e) {
  for (const EnumName<E>& n : enum_names(E{}))
    if (n.value == e) return n.name;
  return "?";
}

// The value named `s`, if any (names are matched exactly).
template <NamedEnum E>
constexpr std::optional<E> parse_enum(std::string_view s) {
  for (const EnumName<E>& n : enum_names(E{}))
    if (s == n.name) return n.value;
  return std::nullopt;
}

// Every name, in the table's order.
template <NamedEnum E>
std::vector<std::string> enum_name_list() {
  std::vector<std::string> names;
  for (const EnumName<E>& n : enum_names(E{})) names.emplace_back(n.name);
  return names;
}

// Every value, in the table's order.
template <NamedEnum E>
constexpr auto enum_values() {
  constexpr std::span<const EnumName<E>> table = enum_names(E{});
  std::array<E, table.size()> values{};
  for (size_t i = 0; i < table.size(); ++i) values[i] = table[i].value;
  return values;
}

// The value after `e` in the table's order; after the last, the first.
template <NamedEnum E>
constexpr E next_in_table(E e) {
  constexpr auto values = enum_values<E>();
  for (size_t i = 0; i < values.size(); ++i)
    if (values[i] == e) return values[(i + 1) % values.size()];
  return values[0];
}

// "a|b|c" (or with another separator).
inline std::string join_names(const std::vector<std::string>& names, std::string_view separator = "|") {
  std::string out;
  for (const std::string& n : names) out.append(out.empty() ? "" : separator).append(n);
  return out;
}

}  // namespace pv
