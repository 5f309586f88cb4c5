#include "core/predict/slab_layer_text.h"

#include <charconv>
#include <cmath>

#include "core/common/error.h"

namespace unscatter {
namespace {

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  size_t begin = 0;
  for (;;) {
    const size_t end = text.find(separator, begin);
    parts.push_back(text.substr(begin, end == std::string::npos ? std::string::npos : end - begin));
    if (end == std::string::npos) return parts;
    begin = end + 1;
  }
}

double parse_number(const std::string& text, const std::string& what) {
  double value = 0.0;
  const char* first = text.data();
  const char* last = text.data() + text.size();
  // from_chars takes no leading '+'; accept it as people type it.
  if (first != last && *first == '+') ++first;
  const auto [end, error] = std::from_chars(first, last, value);
  if (error != std::errc() || end != last || first == last || !std::isfinite(value))
    throw Error(what + ": '" + text + "' is not a number");
  return value;
}

}  // namespace

std::vector<double> parse_channel_values(const std::string& text, const std::string& what) {
  if (text.empty()) throw Error(what + " is empty");
  std::vector<double> values;
  for (const std::string& part : split(text, ',')) values.push_back(parse_number(part, what));
  if (values.size() > 3)
    throw Error(what + " '" + text + "' gives " + std::to_string(values.size()) +
                " values; give one, or one per R, G, B channel");
  return values;
}

SlabLayer parse_slab_layer(const std::string& text, const std::vector<double>& default_g) {
  // Errors are worded for `unscatter slab`, the reader who typed the text.
  const std::string what = "--layer " + text;
  const std::vector<std::string> fields = split(text, ':');
  if (fields.size() != 3 && fields.size() != 4)
    throw Error(what + ": expected ALBEDO:SIGMA_T:THICKNESS_MM[:G]");
  SlabLayer layer;
  layer.albedo = parse_channel_values(fields[0], what + " albedo");
  layer.sigma_t = parse_channel_values(fields[1], what + " sigma_t");
  layer.thickness_mm = parse_number(fields[2], what + " thickness");
  layer.g = fields.size() == 4 ? parse_channel_values(fields[3], what + " g") : default_g;
  return layer;
}

}  // namespace unscatter
