#include "mrtmp/common/error.h"

namespace mrtmp {
namespace {

std::string Describe(const std::string& source, const std::string& field, const std::string& value,
                     const std::string& problem) {
  std::string text = source.empty() ? std::string("input") : source;
  if (!field.empty()) text += ": " + field;
  if (!value.empty()) text += " = " + value;
  text += ": " + problem;
  return text;
}

}  // namespace

ConfigError::ConfigError(std::string source, std::string field, std::string value,
                         std::string problem)
    : std::runtime_error(Describe(source, field, value, problem)),
      source_(std::move(source)),
      field_(std::move(field)),
      value_(std::move(value)),
      problem_(std::move(problem)) {}

}  // namespace mrtmp
