#include "mrtmp/common/yaml_field.h"

#include <algorithm>
#include <cmath>

#include "mrtmp/common/paths.h"

namespace mrtmp {

YamlField::YamlField(YAML::Node node, std::string source, std::string path)
    : node_(std::move(node)), source_(std::move(source)), path_(std::move(path)) {}

YamlField YamlField::Parse(const std::string& text, const std::string& source) {
  try {
    return YamlField(YAML::Load(text), source, "");
  } catch (const YAML::ParserException& e) {
    throw ConfigError(source, "line " + std::to_string(e.mark.line + 1), "",
                      "not valid YAML: " + e.msg);
  }
}

YamlField YamlField::Load(const std::string& path) { return Parse(ReadFile(path), path); }

bool YamlField::Has(const std::string& key) const {
  return node_.IsMap() && node_[key] && !node_[key].IsNull();
}

YamlField YamlField::operator[](const std::string& key) const {
  const std::string child = path_.empty() ? key : path_ + "." + key;
  if (!node_.IsMap()) Fail("expected a map with the field '" + key + "'");
  YAML::Node n = node_[key];
  if (!n || n.IsNull()) throw ConfigError(source_, child, "", "missing required field");
  return YamlField(n, source_, child);
}

YamlField YamlField::operator[](std::size_t index) const {
  if (!node_.IsSequence()) Fail("expected a list");
  const std::string child = path_ + "[" + std::to_string(index) + "]";
  if (index >= node_.size()) throw ConfigError(source_, child, "", "missing list element");
  return YamlField(node_[index], source_, child);
}

std::vector<YamlField> YamlField::Elements() const {
  if (!node_.IsSequence()) Fail("expected a list");
  std::vector<YamlField> out;
  for (std::size_t i = 0; i < node_.size(); ++i) out.push_back((*this)[i]);
  return out;
}

std::vector<std::string> YamlField::Keys() const {
  if (!node_.IsMap()) Fail("expected a map");
  std::vector<std::string> out;
  for (const auto& kv : node_) {
    if (!kv.first.IsScalar()) Fail("field names must be plain strings");
    const std::string key = kv.first.Scalar();
    // yaml-cpp keeps the first of two equal keys and drops the other silently.
    if (std::find(out.begin(), out.end(), key) != out.end()) {
      throw ConfigError(source_, path_.empty() ? key : path_ + "." + key, "", "duplicate field");
    }
    out.push_back(key);
  }
  return out;
}

std::string YamlField::ValueText() const {
  if (!node_ || node_.IsNull()) return "null";
  if (node_.IsScalar()) return node_.Scalar();
  YAML::Emitter e;
  e << YAML::Flow << node_;
  std::string text = e.c_str();
  if (text.size() > 120) text = text.substr(0, 117) + "...";
  return text;
}

void YamlField::Fail(const std::string& problem) const {
  throw ConfigError(source_, path_, ValueText(), problem);
}

std::string YamlField::AsString() const {
  if (!node_.IsScalar()) Fail("expected a string");
  return node_.Scalar();
}

double YamlField::AsDouble() const {
  if (!node_.IsScalar()) Fail("expected a number");
  double v = 0;
  try {
    v = node_.as<double>();
  } catch (const YAML::Exception&) {
    Fail("expected a number");
  }
  if (!std::isfinite(v)) Fail("must be a finite number");
  return v;
}

double YamlField::AsPositive() const {
  const double v = AsDouble();
  if (!(v > 0)) Fail("must be positive");
  return v;
}

long long YamlField::AsInt() const {
  if (!node_.IsScalar()) Fail("expected an integer");
  try {
    return node_.as<long long>();
  } catch (const YAML::Exception&) {
    Fail("expected an integer");
  }
}

bool YamlField::AsBool() const {
  if (!node_.IsScalar()) Fail("expected true or false");
  try {
    return node_.as<bool>();
  } catch (const YAML::Exception&) {
    Fail("expected true or false");
  }
}

std::vector<double> YamlField::AsDoubles(int expected_size) const {
  if (!node_.IsSequence()) Fail("expected a list of numbers");
  if (expected_size >= 0 && node_.size() != static_cast<std::size_t>(expected_size)) {
    Fail("expected " + std::to_string(expected_size) + " numbers, got " +
         std::to_string(node_.size()));
  }
  std::vector<double> out;
  for (const auto& e : Elements()) out.push_back(e.AsDouble());
  return out;
}

std::vector<std::string> YamlField::AsStrings() const {
  if (!node_.IsSequence()) Fail("expected a list of strings");
  std::vector<std::string> out;
  for (const auto& e : Elements()) out.push_back(e.AsString());
  return out;
}

void YamlField::RejectUnknownKeys(const std::vector<std::string>& allowed) const {
  for (const auto& key : Keys()) {
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      throw ConfigError(source_, path_.empty() ? key : path_ + "." + key, "",
                        "unknown field (expected one of: " + list + ")");
    }
  }
}

}  // namespace mrtmp
