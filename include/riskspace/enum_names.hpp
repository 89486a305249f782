// The names of enum values as files, the command line and outputs spell them: one table per enum, next to
// the enum, read both ways (xxxName() for outputs, enumFromName for the loaders' choices), so that what a
// run writes is what a scenario file accepts.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace riskspace {

template <class Enum>
struct NamedValue {
  Enum value;
  const char* name;
};

/// Specialized next to each enum: `static constexpr std::array<NamedValue<Enum>, N> table`, in the order
/// messages list the choices (the default first, mostly).
template <class Enum>
struct EnumNames;

/// The name of `value` ("?" for a value outside the table).
template <class Enum>
constexpr const char* enumName(Enum value) noexcept {
  for (const auto& e : EnumNames<Enum>::table)
    if (e.value == value) return e.name;
  return "?";
}

/// The value called `name`, if any.
template <class Enum>
constexpr std::optional<Enum> enumFromName(std::string_view name) noexcept {
  for (const auto& e : EnumNames<Enum>::table)
    if (name == e.name) return e.value;
  return std::nullopt;
}

/// "a, b, c": every name, for messages.
template <class Enum>
std::string enumNameList() {
  std::string s;
  for (const auto& e : EnumNames<Enum>::table) s += (s.empty() ? "" : ", ") + std::string(e.name);
  return s;
}

}  // namespace riskspace
