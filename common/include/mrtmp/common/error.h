#pragma once

/// @file
/// Errors of mrtmp. Expected failures are values (Expected<T, E>; a check that yields
/// nothing but a verdict is a Check); exceptions are only for broken contracts and bad
/// configuration (ConfigError), caught in main or at the DDS boundary.

#include <stdexcept>
#include <string>
#include <utility>
#include <variant>

namespace mrtmp {

/// Bad input from a file or the command line. The message names the file, the
/// field and the offending value, so that the user can fix it without a debugger.
class ConfigError : public std::runtime_error {
 public:
  /// @param source file path, or "command line"
  /// @param field  dotted path of the field inside the source, e.g. objects[3].pose.position
  /// @param value  the offending value as text (may be empty)
  /// @param problem what is wrong with it
  ConfigError(std::string source, std::string field, std::string value, std::string problem);

  const std::string& source() const { return source_; }
  const std::string& field() const { return field_; }
  const std::string& value() const { return value_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string source_;
  std::string field_;
  std::string value_;
  std::string problem_;
};

/// A value or an error, for failures that callers are expected to handle.
/// A small stand-in for C++23 std::expected.
template <class T, class E>
class Expected {
 public:
  Expected(T value) : data_(std::in_place_index<0>, std::move(value)) {}  // NOLINT
  static Expected Failure(E error) { return Expected(std::in_place_index<1>, std::move(error)); }

  bool has_value() const { return data_.index() == 0; }
  explicit operator bool() const { return has_value(); }

  /// Precondition: has_value().
  const T& value() const& { return std::get<0>(data_); }
  T& value() & { return std::get<0>(data_); }
  T&& value() && { return std::get<0>(std::move(data_)); }
  const T& operator*() const& { return value(); }
  const T* operator->() const { return &value(); }

  /// Precondition: !has_value().
  const E& error() const { return std::get<1>(data_); }

 private:
  template <std::size_t I, class U>
  Expected(std::in_place_index_t<I> tag, U&& u) : data_(tag, std::forward<U>(u)) {}
  std::variant<T, E> data_;
};

/// What a passed Check holds.
struct Ok {
  bool operator==(const Ok&) const = default;
};

/// A check that passes (Ok) or fails with why: of a received message, of a command, of a
/// path. `if (const Check c = ...; !c) use(c.error());`
using Check = Expected<Ok, std::string>;

/// A failed Check saying `why`.
inline Check Fails(std::string why) { return Check::Failure(std::move(why)); }

}  // namespace mrtmp
