#pragma once

/// @file
/// Reading YAML with errors that name the file, the field and the value.

#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "mrtmp/common/error.h"

namespace mrtmp {

/// A YAML node together with where it sits (source file and field path), so that every
/// conversion failure becomes a ConfigError naming file, field and value.
class YamlField {
 public:
  YamlField(YAML::Node node, std::string source, std::string path);

  /// Parses YAML text; a syntax error becomes a ConfigError with the line number.
  static YamlField Parse(const std::string& text, const std::string& source);
  /// Reads and parses a file.
  static YamlField Load(const std::string& path);

  const std::string& source() const { return source_; }
  const std::string& path() const { return path_; }
  const YAML::Node& node() const { return node_; }

  bool Has(const std::string& key) const;
  bool IsMap() const { return node_.IsMap(); }
  bool IsSequence() const { return node_.IsSequence(); }
  std::size_t size() const { return node_.size(); }

  /// A required member; throws when missing.
  YamlField operator[](const std::string& key) const;
  /// A sequence element; throws when out of range.
  YamlField operator[](std::size_t index) const;
  /// Elements of a sequence (throws when not a sequence).
  std::vector<YamlField> Elements() const;
  /// Keys of a map (throws when not a map).
  std::vector<std::string> Keys() const;

  std::string AsString() const;
  /// A finite number.
  double AsDouble() const;
  /// A finite number > 0.
  double AsPositive() const;
  long long AsInt() const;
  bool AsBool() const;
  /// A sequence of finite numbers; `expected_size` < 0 accepts any length.
  std::vector<double> AsDoubles(int expected_size = -1) const;
  std::vector<std::string> AsStrings() const;

  /// Throws ConfigError for this field with its value rendered as text.
  [[noreturn]] void Fail(const std::string& problem) const;

  /// Throws when the map has a key outside `allowed` (catches typos in field names).
  void RejectUnknownKeys(const std::vector<std::string>& allowed) const;

  /// The node's value as one-line text, for error messages.
  std::string ValueText() const;

 private:
  YAML::Node node_;
  std::string source_;
  std::string path_;
};

}  // namespace mrtmp
