// Enums that have names: one table per enum gives its names for the command line, scene files,
// messages and reports, so that parsing, printing and "expected over, add or max" all come
// from one list. An enum E opts in by declaring, in its own namespace,
//   inline constexpr EnumName<E> kENames[] = {{E::A, "a"}, {E::B, "b"}};
//   constexpr std::span<const EnumName<E>> enum_names(E) { return kENames; }
// which argument-dependent lookup finds.
#pragma once

#include <concepts>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace surf4 {

template <typename E>
struct EnumName {
  E value;
  std::string_view name;
};

template <typename E>
concept NamedEnum = requires(E e) {
  { enum_names(e) } -> std::convertible_to<std::span<const EnumName<E>>>;
};

// The name of `value` ("" for a value the table does not list, which is a bug).
template <NamedEnum E>
constexpr std::string_view enum_name(E value) {
  for (const EnumName<E>& n : enum_names(E{}))
    if (n.value == value) return n.name;
  return {};
}

// The value named `name` exactly, or nullopt.
template <NamedEnum E>
constexpr std::optional<E> parse_enum(std::string_view name) {
  for (const EnumName<E>& n : enum_names(E{}))
    if (n.name == name) return n.value;
  return std::nullopt;
}

// The names in table order, for messages and help: "over, add or max" (or "over|add|max").
template <NamedEnum E>
std::string enum_choices(std::string_view last = " or ", std::string_view between = ", ") {
  const auto names = enum_names(E{});
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) out += i + 1 == names.size() ? last : between;
    out += names[i].name;
  }
  return out;
}

}  // namespace surf4
