#include "driver/tray_file.h"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "core/common/error.h"

namespace unscatter {
namespace {

using nlohmann::json;

class Reader {
 public:
  explicit Reader(std::filesystem::path path) : path_(std::move(path)) {}
  [[noreturn]] void fail(const std::string& key, const std::string& problem) const {
    throw InputError(path_.string() + ": " + key + ": " + problem);
  }
  void only_keys(const json& object, const std::string& where,
                 const std::set<std::string>& known) const {
    for (const auto& [key, value] : object.items())
      if (!known.count(key)) fail(where.empty() ? key : where + "." + key, "unknown key");
  }
  double number(const json& value, const std::string& key) const {
    if (!value.is_number()) fail(key, "must be a number");
    const double v = value.get<double>();
    if (!std::isfinite(v)) fail(key, "must be finite");
    return v;
  }
  std::string text(const json& value, const std::string& key) const {
    if (!value.is_string()) fail(key, "must be a string");
    return value.get<std::string>();
  }
  std::array<double, 2> position(const json& value, const std::string& key) const {
    if (!value.is_array() || value.size() != 2) fail(key, "must be [x, y] in mm");
    const std::array<double, 2> at = {number(value[0], key + "[0]"), number(value[1], key + "[1]")};
    if (at[0] < 0.0 || at[1] < 0.0) fail(key, "must not be negative (mm from the tray's corner)");
    return at;
  }

 private:
  std::filesystem::path path_;
};

}  // namespace

TrayFile read_tray_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open the tray job file");
  json doc;
  try {
    doc = json::parse(in);
  } catch (const json::parse_error& e) {
    throw InputError(path.string() + ": not JSON (" + e.what() + ")");
  }
  const Reader r(path);
  if (!doc.is_object()) r.fail("(top level)", "must be an object with \"parts\"");
  r.only_keys(doc, "", {"format", "profile", "arrange", "gap_mm", "parts"});
  TrayFile file;
  file.path = path;
  if (doc.contains("format") && r.text(doc["format"], "format") != "unscatter-tray/1")
    r.fail("format", "expected \"unscatter-tray/1\"");
  if (doc.contains("profile")) file.profile = r.text(doc["profile"], "profile");
  if (doc.contains("arrange")) {
    if (!doc["arrange"].is_boolean()) r.fail("arrange", "must be true or false");
    file.arrange = doc["arrange"].get<bool>();
  }
  if (doc.contains("gap_mm")) {
    file.gap_mm = r.number(doc["gap_mm"], "gap_mm");
    if (*file.gap_mm < 0.0) r.fail("gap_mm", "must not be negative");
  }
  if (!doc.contains("parts") || !doc["parts"].is_array() || doc["parts"].empty())
    r.fail("parts", "must be a non-empty array of parts");
  const std::filesystem::path folder = path.parent_path();
  for (size_t i = 0; i < doc["parts"].size(); ++i) {
    const json& entry = doc["parts"][i];
    const std::string where = "parts[" + std::to_string(i) + "]";
    if (!entry.is_object()) r.fail(where, "must be an object");
    r.only_keys(entry, where,
                {"model", "units", "scale", "size_mm", "up", "rotation_deg", "mode", "position_mm",
                 "positions_mm", "count"});
    TrayFilePart part;
    if (!entry.contains("model")) r.fail(where + ".model", "missing");
    part.model = r.text(entry["model"], where + ".model");
    if (part.model.is_relative()) part.model = folder / part.model;
    if (entry.contains("units")) {
      part.units = r.text(entry["units"], where + ".units");
      if (*part.units != "mm" && *part.units != "cm" && *part.units != "m" && *part.units != "in")
        r.fail(where + ".units", "must be \"mm\", \"cm\", \"m\" or \"in\"");
    }
    if (entry.contains("up")) {
      part.up = r.text(entry["up"], where + ".up");
      if (*part.up != "x" && *part.up != "y" && *part.up != "z")
        r.fail(where + ".up", "must be \"x\", \"y\" or \"z\"");
    }
    if (entry.contains("mode")) {
      part.mode = r.text(entry["mode"], where + ".mode");
      if (*part.mode != "compensate" && *part.mode != "planar" && *part.mode != "direct")
        r.fail(where + ".mode", "must be \"compensate\", \"planar\" or \"direct\"");
    }
    if (entry.contains("scale")) {
      const json& s = entry["scale"];
      if (s.is_number()) {
        part.scale = glm::dvec3(r.number(s, where + ".scale"));
      } else if (s.is_array() && s.size() == 3) {
        part.scale =
            glm::dvec3(r.number(s[0], where + ".scale[0]"), r.number(s[1], where + ".scale[1]"),
                       r.number(s[2], where + ".scale[2]"));
      } else {
        r.fail(where + ".scale", "must be a number or [sx, sy, sz]");
      }
      if (part.scale->x == 0.0 || part.scale->y == 0.0 || part.scale->z == 0.0)
        r.fail(where + ".scale", "must not be zero on any axis");
    }
    if (entry.contains("size_mm")) {
      part.size_mm = r.number(entry["size_mm"], where + ".size_mm");
      if (!(*part.size_mm > 0.0)) r.fail(where + ".size_mm", "must be positive");
    }
    if (entry.contains("rotation_deg"))
      part.rotation_deg = r.number(entry["rotation_deg"], where + ".rotation_deg");
    if (entry.contains("count")) {
      if (!entry["count"].is_number_integer() || entry["count"].get<int64_t>() < 1 ||
          entry["count"].get<int64_t>() > 10000)
        r.fail(where + ".count", "must be a whole number from 1 to 10000");
      part.count = entry["count"].get<int>();
    }
    if (entry.contains("position_mm") && entry.contains("positions_mm"))
      r.fail(where, "give position_mm or positions_mm, not both");
    if (entry.contains("position_mm")) {
      if (part.count != 1) r.fail(where + ".position_mm", "one position for several copies");
      part.positions_mm.push_back(r.position(entry["position_mm"], where + ".position_mm"));
    }
    if (entry.contains("positions_mm")) {
      const json& list = entry["positions_mm"];
      if (!list.is_array() || list.size() != size_t(part.count))
        r.fail(where + ".positions_mm",
               "must hold one [x, y] per copy (" + std::to_string(part.count) + ")");
      for (size_t c = 0; c < list.size(); ++c)
        part.positions_mm.push_back(
            r.position(list[c], where + ".positions_mm[" + std::to_string(c) + "]"));
    }
    file.parts.push_back(std::move(part));
  }
  return file;
}

}  // namespace unscatter
