// What the scene's code needs to know about the types a schema field may have (scene_fields.h):
// private to core/scene.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <type_traits>

#include "core/util/enum_names.h"

namespace surf4::scene_types {

template <typename T>
struct Optional : std::false_type {};
template <typename T>
struct Optional<std::optional<T>> : std::true_type {
  using type = T;
};

template <typename T>
struct List : std::false_type {};
template <std::size_t N>
struct List<std::array<double, N>> : std::true_type {
  static constexpr std::size_t size = N;
};

template <typename T>
inline constexpr bool is_optional = Optional<T>::value;
template <typename T>
inline constexpr bool is_list = List<T>::value;
template <typename T>
inline constexpr bool is_integer = std::is_same_v<T, int> || std::is_same_v<T, uint64_t>;

}  // namespace surf4::scene_types
