#include "formats/profile_json.h"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string_view>

#include <nlohmann/json.hpp>

#include "core/common/error.h"
#include "formats/cmykw_table_io.h"
#include "formats/gamut_io.h"
#include "formats/halftone_coverage_io.h"
#include "formats/json_text.h"
#include "formats/pair_gamut_io.h"
#include "formats/reflectance_curve_io.h"
#include "formats/text_fields.h"

namespace unscatter {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// ---------------------------------------------------------------------------------------------
// The schema. One row per key, in the spirit of PrusaSlicer's ConfigDef: the walker below
// takes the kind, unit, range and need from here, so adding a key is one row plus the line
// that copies it into PrinterProfile.

enum class Kind {
  Text,        // non-empty string
  Id,          // string of [a-z0-9._-]
  Quantity,    // string "<count numbers> <unit>", converted to the dimension's canonical unit
  Integer,     // JSON integer
  Number,      // JSON number
  Numbers,     // JSON array of `count` numbers
  NumberOr3,   // JSON number (same for R, G, B) or array of 3 numbers
  Rgb8,        // JSON array of 3 integers
  Enum,        // string, one of `choices` ('|'-separated)
  Path,        // non-empty string, a file path relative to the profile that sets it
  Object,      // nested keys described by rows "<key>.<child>"
  RoleMap,     // object whose keys are material roles, each described by rows "<key>.*.<child>"
  FreeObject,  // object with any content (informational)
};

enum class Dim { None, Length, Resolution, Extinction };

enum class Need {
  Optional,
  Always,  // whenever the enclosing object is present
  Print    // only for ProfileUse::Print
};

constexpr double kInf = std::numeric_limits<double>::infinity();

struct KeyDef {
  const char* key;  // dotted path; "*" stands for a material role
  Kind kind;
  Dim dim = Dim::None;
  int count = 1;
  double min = -kInf;
  double max = kInf;
  bool min_open = false;  // true: value must be > min instead of >= min
  bool max_open = false;
  Need need = Need::Always;
  const char* choices = "";
  const char* tooltip = "";
};

// clang-format off
const KeyDef kSchema[] = {
  {.key = "id", .kind = Kind::Id,
   .tooltip = "Short identifier used on the command line, [a-z0-9._-]."},
  {.key = "name", .kind = Kind::Text, .tooltip = "Human-readable printer name."},
  {.key = "vendor", .kind = Kind::Text, .need = Need::Optional, .tooltip = "Printer vendor."},
  {.key = "inherits", .kind = Kind::Text, .need = Need::Optional,
   .tooltip = "Name of the parent profile, looked up as <name>.json beside this file, then in "
              "the profile folders. This file's keys override the parent's."},
  {.key = "tray", .kind = Kind::Quantity, .dim = Dim::Length, .count = 3, .min = 0,
   .min_open = true, .tooltip = "Build tray size X x Y x Z, e.g. '490 x 390 x 200 mm'."},
  {.key = "resolution", .kind = Kind::Quantity, .dim = Dim::Resolution, .count = 2, .min = 0,
   .min_open = true, .tooltip = "Printer resolution X x Y, e.g. '600 x 300 dpi'."},
  {.key = "layer_thickness", .kind = Kind::Quantity, .dim = Dim::Length, .min = 0,
   .min_open = true, .tooltip = "Slice thickness, e.g. '27 um'."},
  {.key = "clear_coat", .kind = Kind::Quantity, .dim = Dim::Length, .min = 0,
   .tooltip = "Thickness of the clear shell around the colour volume, e.g. '0.12 mm'."},
  {.key = "max_colors_per_slice", .kind = Kind::Integer, .min = 1, .max = 16,
   .tooltip = "How many distinct materials one slice may use."},
  {.key = "index_of_refraction", .kind = Kind::Number, .min = 1, .max = 3,
   .tooltip = "Index of refraction of the cured materials (all alike)."},
  {.key = "materials", .kind = Kind::RoleMap,
   .tooltip = "The six materials by role: cyan, magenta, yellow, black, white, clear."},
  {.key = "materials.*", .kind = Kind::Object, .tooltip = "One material."},
  {.key = "materials.*.name", .kind = Kind::Text, .tooltip = "Material name, e.g. 'VeroCyan-V'."},
  {.key = "materials.*.label", .kind = Kind::Rgb8, .min = 0, .max = 255,
   .tooltip = "Colour of the material in the slice images: distinct, never 0 0 0."},
  {.key = "materials.*.display_srgb", .kind = Kind::Rgb8, .min = 0, .max = 255,
   .need = Need::Optional, .tooltip = "sRGB colour of a thick patch (calibration input)."},
  {.key = "materials.*.sigma_t", .kind = Kind::Quantity, .dim = Dim::Extinction, .count = 3,
   .min = 0, .tooltip = "Extinction coefficient per R, G, B, e.g. '6 9 24 1/mm'."},
  {.key = "materials.*.albedo", .kind = Kind::Numbers, .count = 3, .min = 0, .max = 1,
   .need = Need::Print, .tooltip = "Single-scattering albedo per R, G, B (from calibration)."},
  {.key = "materials.*.g", .kind = Kind::NumberOr3, .min = -1, .max = 1, .min_open = true,
   .max_open = true, .tooltip = "Henyey-Greenstein anisotropy, one value or one per R, G, B."},
  {.key = "mapping", .kind = Kind::Object, .need = Need::Print,
   .tooltip = "The RGB -> CMYKW look-up table (written by 'unscatter calibrate')."},
  {.key = "mapping.reflectance_model", .kind = Kind::Enum, .choices = "elek2017-eq4|monte-carlo",
   .tooltip = "Thick-slab reflectance curve the table was built with."},
  {.key = "mapping.mixture_levels", .kind = Kind::Integer, .min = 2,
   .tooltip = "Levels per material of the mixture grid the table was built from."},
  {.key = "mapping.table", .kind = Kind::Path,
   .tooltip = "Table file, relative to the folder of the profile that sets it."},
  {.key = "calibration", .kind = Kind::FreeObject, .need = Need::Optional,
   .tooltip = "How the profile was calibrated (command, seed, notes); informational."},
};
// clang-format on

struct UnitDef {
  std::string_view name;
  Dim dim;
  double to_canonical;
};

const UnitDef kUnits[] = {
    {"mm", Dim::Length, 1.0},         {"um", Dim::Length, 1e-3},
    {"\xC2\xB5m", Dim::Length, 1e-3},  // micro sign
    {"\xCE\xBCm", Dim::Length, 1e-3},  // Greek mu, which keyboards often give instead
    {"cm", Dim::Length, 10.0},        {"m", Dim::Length, 1000.0},
    {"in", Dim::Length, 25.4},        {"dpi", Dim::Resolution, 1.0},
    {"1/mm", Dim::Extinction, 1.0},   {"1/cm", Dim::Extinction, 0.1},
    {"1/m", Dim::Extinction, 1e-3},
};

struct DimInfo {
  const char* noun;  // with its article, for messages
  const char* canonical;
  const char* accepted;
};

DimInfo dim_info(Dim dim) {
  switch (dim) {
    case Dim::Length:
      return {"a length", "mm", "mm, um, cm, m or in"};
    case Dim::Resolution:
      return {"a resolution", "dpi", "dpi"};
    case Dim::Extinction:
      return {"an extinction", "1/mm", "1/mm, 1/cm or 1/m"};
    case Dim::None:
      break;
  }
  return {"a number", "", ""};
}

constexpr MaterialRole kRoles[] = {MaterialRole::Cyan,  MaterialRole::Magenta, MaterialRole::Yellow,
                                   MaterialRole::Black, MaterialRole::White,   MaterialRole::Clear};

// ---------------------------------------------------------------------------------------------
// Small text helpers.

// Messages must stay on one line even when they quote user text.
std::string one_line(std::string text) {
  for (char& c : text)
    if (c == '\n' || c == '\r' || c == '\t') c = ' ';
  return text;
}

[[noreturn]] void fail(const fs::path& file, const std::string& key, const std::string& message) {
  throw ProfileError(one_line(file.string() + ": " + (key.empty() ? "" : key + ": ") + message));
}

std::string format_number(double v) {
  char buffer[64];
  auto result = std::to_chars(buffer, buffer + sizeof buffer, v);
  return std::string(buffer, result.ptr);
}

std::string join_path(const std::vector<std::string>& path) {
  std::string out;
  for (const auto& segment : path) {
    if (!out.empty()) out += '.';
    out += segment;
  }
  return out;
}

// A short description of a JSON value for "got ..." messages.
std::string describe(const json& v) {
  std::string text = json_text(v);
  if (text.size() > 40) text = text.substr(0, 37) + "...";
  switch (v.type()) {
    case json::value_t::string: {
      std::string s = v.get<std::string>();
      if (s.size() > 60) s = s.substr(0, 57) + "...";
      return "'" + s + "'";
    }
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
    case json::value_t::number_float:
      return "bare number " + text;
    case json::value_t::array:
      return "array " + text;
    case json::value_t::object:
      return "object " + text;
    case json::value_t::boolean:
      return "boolean " + text;
    case json::value_t::null:
      return "null";
    default:
      return text;
  }
}

size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t above = row[j];
      const char ca = static_cast<char>(std::tolower(static_cast<unsigned char>(a[i - 1])));
      const char cb = static_cast<char>(std::tolower(static_cast<unsigned char>(b[j - 1])));
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (ca == cb ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

// " (did you mean 'x'?)" when a candidate is close, else the list of candidates: either way
// the user learns what is accepted without opening the documentation.
std::string suggestion(const std::string& key, const std::vector<std::string>& candidates) {
  const std::string* best = nullptr;
  size_t best_distance = std::numeric_limits<size_t>::max();
  for (const auto& c : candidates) {
    const size_t d = edit_distance(key, c);
    const size_t threshold = std::clamp<size_t>(c.size() / 3, 1, 3);
    if (d <= threshold && d < best_distance) {
      best = &c;
      best_distance = d;
    }
  }
  if (best) return " (did you mean '" + *best + "'?)";
  std::string list;
  for (const auto& c : candidates) list += (list.empty() ? "" : ", ") + c;
  return " (known keys: " + list + ")";
}

const UnitDef* find_unit(std::string_view name) {
  for (const auto& u : kUnits)
    if (u.name == name) return &u;
  return nullptr;
}

std::vector<std::string> split_whitespace(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string token; in >> token;) out.push_back(token);
  return out;
}

// Parses "<numbers separated by spaces or x> <unit>" into values in the canonical unit of
// `want`. Returns an empty string on success, else the reason it failed.
std::string parse_quantity(std::string text, Dim want, std::vector<double>& out) {
  const DimInfo info = dim_info(want);
  // The multiplication sign is what a copy from a datasheet gives.
  for (size_t p; (p = text.find("\xC3\x97")) != std::string::npos;) text.replace(p, 2, " x ");
  std::vector<std::string> tokens = split_whitespace(text);
  if (tokens.empty()) return "empty";

  double scratch = 0.0;
  std::string& last = tokens.back();
  if (parse_double(last, scratch))
    return std::string("missing unit; ") + info.noun + " takes " + info.accepted;
  const UnitDef* unit = find_unit(last);
  if (unit) {
    tokens.pop_back();
  } else {
    // "0.12mm": the number runs into the unit.
    auto [ptr, ec] = std::from_chars(last.data(), last.data() + last.size(), scratch);
    const std::string_view rest(ptr, static_cast<size_t>(last.data() + last.size() - ptr));
    if (ec == std::errc() && ptr != last.data() && (unit = find_unit(rest)) != nullptr)
      last.resize(static_cast<size_t>(ptr - last.data()));
    else
      return "'" + last + "' is not a unit; " + info.noun + " takes " + info.accepted;
  }
  if (unit->dim != want)
    return std::string(unit->name) + " is " + dim_info(unit->dim).noun + " unit; " + info.noun +
           " takes " + info.accepted;

  // Split "490x390" into "490", "x", "390" so both spellings read alike.
  std::vector<std::string> pieces;
  for (const auto& token : tokens) {
    size_t start = 0;
    for (size_t i = 0; i <= token.size(); ++i) {
      if (i == token.size() || token[i] == 'x' || token[i] == 'X') {
        if (i > start) pieces.push_back(token.substr(start, i - start));
        if (i < token.size()) pieces.emplace_back("x");
        start = i + 1;
      }
    }
  }
  out.clear();
  bool expect_number = true;
  for (const auto& piece : pieces) {
    if (piece == "x") {
      if (expect_number) return "misplaced 'x'";
      expect_number = true;
      continue;
    }
    double v = 0.0;
    if (!parse_double(piece, v)) return "'" + piece + "' is not a number";
    out.push_back(v * unit->to_canonical);
    expect_number = false;
  }
  if (pieces.empty()) return "no number before the unit";
  if (expect_number) return "misplaced 'x'";
  return {};
}

// ---------------------------------------------------------------------------------------------
// Reading and resolving `inherits`.

struct Layer {
  fs::path path;  // as it will be named in messages
  json doc;       // without "inherits"
};

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "", std::string("cannot read profile: ") + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) fail(path, "", "cannot read profile: read error");
  return text.str();
}

// nlohmann keeps the last of duplicated keys silently; a profile that sets a key twice is a
// mistake worth reporting.
struct DuplicateKey {
  std::string path;
};

json parse_json(const fs::path& path) {
  const std::string text = read_text(path);
  struct Frame {
    bool is_object;
    std::vector<std::string> keys;
  };
  std::vector<Frame> stack;
  auto callback = [&stack](int, json::parse_event_t event, json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
        stack.push_back({true, {}});
        break;
      case json::parse_event_t::array_start:
        stack.push_back({false, {}});
        break;
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        if (!stack.empty()) stack.pop_back();
        break;
      case json::parse_event_t::key: {
        const std::string key = parsed.get<std::string>();
        Frame& top = stack.back();
        if (std::find(top.keys.begin(), top.keys.end(), key) != top.keys.end()) {
          std::vector<std::string> where;
          for (size_t i = 0; i + 1 < stack.size(); ++i)
            if (stack[i].is_object && !stack[i].keys.empty()) where.push_back(stack[i].keys.back());
          where.push_back(key);
          throw DuplicateKey{join_path(where)};
        }
        top.keys.push_back(key);
        break;
      }
      case json::parse_event_t::value:
        break;
    }
    return true;
  };
  try {
    return json::parse(text, callback);
  } catch (const DuplicateKey& d) {
    fail(path, d.path, "key appears more than once");
  } catch (const json::parse_error& e) {
    // nlohmann's message carries its own prefix and position; recompute the position from
    // the byte offset and keep only the description.
    size_t line = 1, column = 0;
    for (size_t i = 0; i < std::min<size_t>(e.byte, text.size()); ++i) {
      if (text[i] == '\n') {
        ++line;
        column = 0;
      } else {
        ++column;
      }
    }
    std::string detail = e.what();
    if (auto p = detail.find("] "); p != std::string::npos) detail = detail.substr(p + 2);
    if (detail.rfind("parse error", 0) == 0)
      if (auto p = detail.find(": "); p != std::string::npos) detail = detail.substr(p + 2);
    if (detail.rfind("syntax error ", 0) == 0) detail = detail.substr(13);
    fail(path, "",
         "JSON syntax error at line " + std::to_string(line) + ", column " +
             std::to_string(std::max<size_t>(column, 1)) + ": " + detail);
  } catch (const json::exception& e) {
    // A number too large for a double (out_of_range 406) and the like: found by fuzzing.
    std::string detail = e.what();
    if (auto p = detail.find("] "); p != std::string::npos) detail = detail.substr(p + 2);
    fail(path, "", "not valid JSON: " + detail);
  }
}

bool same_file(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  return fs::equivalent(a, b, ec) && !ec;
}

fs::path canonical_or_self(const fs::path& p) {
  std::error_code ec;
  fs::path c = fs::weakly_canonical(p, ec);
  return ec ? p : c;
}

// The loaded file first, then its parent, ..., the root last.
std::vector<Layer> load_chain(const fs::path& top, const std::vector<fs::path>& dirs) {
  std::vector<Layer> chain;
  std::vector<fs::path> canonical;
  fs::path current = top;
  for (;;) {
    json doc = parse_json(current);
    if (!doc.is_object()) fail(current, "", "expected a JSON object at the top level");
    canonical.push_back(canonical_or_self(current));
    std::string parent;
    if (auto it = doc.find("inherits"); it != doc.end()) {
      if (!it->is_string() || it->get<std::string>().empty())
        fail(current, "inherits",
             "expected the name of the parent profile as a string, got " + describe(*it));
      parent = it->get<std::string>();
      doc.erase(it);
    }
    chain.push_back({current, std::move(doc)});
    if (parent.empty()) return chain;

    // The child's own folder first, so a calibrated profile finds the base it was made from
    // even when that folder is not a profile folder. A file never inherits from itself: a user
    // profile may shadow a shipped one of the same name and still inherit it.
    const std::string file_name = parent + ".json";
    std::vector<fs::path> candidates{current.parent_path() / file_name};
    for (auto it = dirs.rbegin(); it != dirs.rend(); ++it) candidates.push_back(*it / file_name);
    fs::path found;
    for (const auto& c : candidates) {
      std::error_code ec;
      if (fs::is_regular_file(c, ec) && !same_file(c, current)) {
        found = c;
        break;
      }
    }
    if (found.empty()) {
      std::string looked;
      for (const auto& c : candidates) {
        const fs::path folder = c.parent_path();
        looked +=
            (looked.empty() ? "" : ", ") + (folder.empty() ? std::string(".") : folder.string());
      }
      fail(current, "inherits",
           "parent profile '" + parent + "' not found (looked for " + file_name + " in " +
               (looked.empty() ? std::string("no folder") : looked) + ")");
    }
    const fs::path found_canonical = canonical_or_self(found);
    for (size_t i = 0; i < canonical.size(); ++i) {
      if (canonical[i] == found_canonical) {
        std::string cycle;
        for (size_t j = i; j < chain.size(); ++j) cycle += chain[j].path.stem().string() + " -> ";
        cycle += found.stem().string();
        fail(chain[i].path, "inherits", "cycle " + cycle);
      }
    }
    current = found;
  }
}

// Objects merge key by key; anything else in the child replaces the parent's value whole, so
// a child can shorten an array or change a key's type without leftovers from the parent.
void deep_merge(json& base, const json& over) {
  for (auto it = over.begin(); it != over.end(); ++it) {
    auto existing = base.find(it.key());
    if (existing != base.end() && existing->is_object() && it->is_object())
      deep_merge(*existing, *it);
    else
      base[it.key()] = *it;
  }
}

// ---------------------------------------------------------------------------------------------
// Validation of the merged document against kSchema.

struct Value {
  std::vector<double> numbers;
  std::string text;
};

const KeyDef* find_def(const std::string& pattern) {
  for (const auto& def : kSchema)
    if (pattern == def.key) return &def;
  return nullptr;
}

// Rows directly below `pattern` (the top level when empty), as (row, leaf name).
std::vector<std::pair<const KeyDef*, std::string>> children_of(const std::string& pattern) {
  std::vector<std::pair<const KeyDef*, std::string>> out;
  const std::string prefix = pattern.empty() ? "" : pattern + ".";
  for (const auto& def : kSchema) {
    const std::string_view key(def.key);
    if (key.substr(0, prefix.size()) != prefix) continue;
    const std::string_view leaf = key.substr(prefix.size());
    if (leaf.empty() || leaf.find('.') != std::string_view::npos) continue;
    out.emplace_back(&def, std::string(leaf));
  }
  return out;
}

std::string range_text(const KeyDef& def) {
  if (def.max == kInf) return std::string(def.min_open ? "> " : ">= ") + format_number(def.min);
  if (def.min == -kInf) return std::string(def.max_open ? "< " : "<= ") + format_number(def.max);
  return std::string("in ") + (def.min_open ? "(" : "[") + format_number(def.min) + ", " +
         format_number(def.max) + (def.max_open ? ")" : "]");
}

bool in_range(const KeyDef& def, double v) {
  if (def.min_open ? !(v > def.min) : !(v >= def.min)) return false;
  if (def.max_open ? !(v < def.max) : !(v <= def.max)) return false;
  return true;
}

class Validator {
 public:
  Validator(const std::vector<Layer>& chain, ProfileUse use) : chain_(chain), use_(use) {}

  void run(const json& merged) {
    std::vector<std::string> path;
    check_object(merged, "", Kind::Object, path);
  }

  const std::map<std::string, Value>& values() const { return values_; }

  // The most derived file that spells out `path`: that is where the merged value came from.
  size_t origin_index(const std::vector<std::string>& path) const {
    for (size_t i = 0; i < chain_.size(); ++i) {
      const json* node = &chain_[i].doc;
      bool found = true;
      for (const auto& segment : path) {
        if (!node->is_object()) {
          found = false;
          break;
        }
        auto it = node->find(segment);
        if (it == node->end()) {
          found = false;
          break;
        }
        node = &*it;
      }
      if (found) return i;
    }
    return 0;
  }
  const fs::path& origin(const std::vector<std::string>& path) const {
    return chain_[origin_index(path)].path;
  }

  [[noreturn]] void error(const std::vector<std::string>& path, const std::string& message) const {
    fail(origin(path), join_path(path), message);
  }
  // A missing key is in no file; it is the loaded profile that lacks it.
  [[noreturn]] void missing(const std::vector<std::string>& path, const std::string& why) const {
    fail(chain_.front().path, join_path(path), "missing" + why);
  }

 private:
  void check_object(const json& obj, const std::string& pattern, Kind kind,
                    std::vector<std::string>& path) {
    for (auto it = obj.begin(); it != obj.end(); ++it) {
      const std::string& key = it.key();
      std::string child_pattern;
      path.push_back(key);
      if (kind == Kind::RoleMap) {
        std::vector<std::string> roles;
        for (MaterialRole r : kRoles) roles.emplace_back(role_name(r));
        if (std::find(roles.begin(), roles.end(), key) == roles.end())
          error(path, "unknown material role" + suggestion(key, roles));
        child_pattern = pattern + ".*";
      } else {
        child_pattern = pattern.empty() ? key : pattern + "." + key;
      }
      const KeyDef* def = find_def(child_pattern);
      if (!def) {
        std::vector<std::string> known;
        for (const auto& [d, leaf] : children_of(pattern)) known.push_back(leaf);
        error(path, "unknown key" + suggestion(key, known));
      }
      check_value(*def, *it, path);
      path.pop_back();
    }

    if (kind == Kind::RoleMap) {
      for (MaterialRole r : kRoles) {
        if (obj.contains(role_name(r))) continue;
        path.emplace_back(role_name(r));
        missing(path,
                "; a profile needs all six materials cyan, magenta, yellow, black, white "
                "and clear");
      }
      return;
    }
    for (const auto& [def, leaf] : children_of(pattern)) {
      if (leaf == "*" || obj.contains(leaf)) continue;
      if (def->need == Need::Always || (def->need == Need::Print && use_ == ProfileUse::Print)) {
        path.push_back(leaf);
        if (def->need == Need::Print)
          missing(path,
                  ", which printing needs: print with a calibrated profile (made by "
                  "'unscatter calibrate') rather than a base profile");
        std::string doc = def->tooltip;
        if (!doc.empty() && doc.back() == '.') doc.pop_back();
        missing(path, " (" + doc + ")");
      }
    }
  }

  void check_range(const KeyDef& def, const std::vector<std::string>& path, double v,
                   const char* unit) {
    if (in_range(def, v)) return;
    error(path, format_number(v) + (*unit ? std::string(" ") + unit : "") +
                    " is out of range (must be " + range_text(def) + ")");
  }

  void check_value(const KeyDef& def, const json& v, const std::vector<std::string>& path) {
    Value& out = values_[join_path(path)];
    switch (def.kind) {
      case Kind::Object:
      case Kind::RoleMap: {
        if (!v.is_object()) error(path, "expected an object, got " + describe(v));
        std::vector<std::string> inner = path;
        check_object(v, def.key, def.kind, inner);
        return;
      }
      case Kind::FreeObject:
        if (!v.is_object()) error(path, "expected an object, got " + describe(v));
        return;
      case Kind::Text:
      case Kind::Path:
        if (!v.is_string()) error(path, "expected a string, got " + describe(v));
        out.text = v.get<std::string>();
        if (out.text.empty()) error(path, "must not be empty");
        return;
      case Kind::Id: {
        if (!v.is_string()) error(path, "expected a string, got " + describe(v));
        out.text = v.get<std::string>();
        const bool ok =
            !out.text.empty() && std::all_of(out.text.begin(), out.text.end(), [](char c) {
              return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '.' || c == '_' ||
                     c == '-';
            });
        if (!ok)
          error(path, "'" + out.text +
                          "' is not a valid id (use lower-case letters, digits, '.', "
                          "'_' and '-')");
        return;
      }
      case Kind::Enum: {
        std::vector<std::string> choices;
        std::istringstream in(def.choices);
        for (std::string c; std::getline(in, c, '|');) choices.push_back(c);
        std::string list;
        for (const auto& c : choices) list += (list.empty() ? "'" : ", '") + c + "'";
        if (!v.is_string()) error(path, "expected one of " + list + ", got " + describe(v));
        out.text = v.get<std::string>();
        if (std::find(choices.begin(), choices.end(), out.text) == choices.end())
          error(path, "expected one of " + list + ", got '" + out.text + "'");
        return;
      }
      case Kind::Integer:
        if (!v.is_number_integer()) error(path, "expected an integer, got " + describe(v));
        out.numbers = {v.get<double>()};
        check_range(def, path, out.numbers[0], "");
        return;
      case Kind::Number:
        if (!v.is_number()) error(path, "expected a number, got " + describe(v));
        out.numbers = {v.get<double>()};
        check_range(def, path, out.numbers[0], "");
        return;
      case Kind::NumberOr3:
        if (v.is_number()) {
          out.numbers.assign(3, v.get<double>());
          check_range(def, path, out.numbers[0], "");
          return;
        }
        [[fallthrough]];
      case Kind::Numbers:
      case Kind::Rgb8: {
        const bool integers = def.kind == Kind::Rgb8;
        const char* what = integers ? "integer" : "number";
        const int count = def.kind == Kind::Numbers ? def.count : 3;
        const std::string expected =
            def.kind == Kind::NumberOr3
                ? "expected a number or an array of 3 numbers"
                : "expected an array of " + std::to_string(count) + " " + what + "s";
        if (!v.is_array() || v.size() != static_cast<size_t>(count))
          error(path, expected + ", got " + describe(v));
        out.numbers.clear();
        for (const auto& element : v) {
          if (integers ? !element.is_number_integer() : !element.is_number())
            error(path, expected + ", got " + describe(v));
          out.numbers.push_back(element.get<double>());
        }
        for (double x : out.numbers) check_range(def, path, x, "");
        return;
      }
      case Kind::Quantity: {
        const DimInfo info = dim_info(def.dim);
        const std::string expected =
            def.count == 1
                ? std::string("expected ") + info.noun + " in " + info.canonical
                : "expected " + std::to_string(def.count) + " values in " + info.canonical;
        if (!v.is_string())
          error(path, expected + " as a string such as '" +
                          (def.count == 1   ? "1 "
                           : def.count == 2 ? "1 x 2 "
                                            : "1 2 3 ") +
                          info.canonical + "', got " + describe(v));
        const std::string raw = v.get<std::string>();
        std::string reason = parse_quantity(raw, def.dim, out.numbers);
        if (reason.empty() && out.numbers.size() != static_cast<size_t>(def.count))
          reason =
              std::to_string(out.numbers.size()) + (out.numbers.size() == 1 ? " value" : " values");
        if (!reason.empty()) error(path, expected + ", got '" + raw + "' (" + reason + ")");
        for (double x : out.numbers) check_range(def, path, x, info.canonical);
        return;
      }
    }
  }

  const std::vector<Layer>& chain_;
  ProfileUse use_;
  std::map<std::string, Value> values_;
};

glm::dvec3 to_vec3(const std::vector<double>& v) {
  return {v[0], v[1], v[2]};
}

std::string rgb_text(const std::array<unsigned char, 3>& c) {
  return std::to_string(c[0]) + " " + std::to_string(c[1]) + " " + std::to_string(c[2]);
}

PrinterProfile build_profile(const std::vector<Layer>& chain, const Validator& validator,
                             ProfileUse use) {
  const auto& values = validator.values();
  auto get = [&values](const std::string& key) -> const Value* {
    auto it = values.find(key);
    return it == values.end() ? nullptr : &it->second;
  };
  PrinterProfile p;
  p.source = chain.front().path;
  p.id = get("id")->text;
  p.name = get("name")->text;
  if (const Value* v = get("vendor")) p.vendor = v->text;
  const auto& tray = get("tray")->numbers;
  p.tray_mm = {tray[0], tray[1], tray[2]};
  p.dpi_x = get("resolution")->numbers[0];
  p.dpi_y = get("resolution")->numbers[1];
  p.layer_mm = get("layer_thickness")->numbers[0];
  p.clear_coat_mm = get("clear_coat")->numbers[0];
  p.max_colors_per_slice = static_cast<int>(get("max_colors_per_slice")->numbers[0]);
  p.index_of_refraction = get("index_of_refraction")->numbers[0];

  for (MaterialRole role : kRoles) {
    const std::string prefix = std::string("materials.") + role_name(role) + ".";
    Material m;
    m.role = role;
    m.name = get(prefix + "name")->text;
    const auto& label = get(prefix + "label")->numbers;
    for (size_t i = 0; i < 3; ++i) m.label[i] = static_cast<unsigned char>(label[i]);
    if (const Value* v = get(prefix + "display_srgb"))
      for (size_t i = 0; i < 3; ++i) m.display_srgb[i] = static_cast<int>(v->numbers[i]);
    m.sigma_t = to_vec3(get(prefix + "sigma_t")->numbers);
    if (const Value* v = get(prefix + "albedo")) m.albedo = to_vec3(v->numbers);
    m.g = to_vec3(get(prefix + "g")->numbers);
    p.materials.push_back(m);
  }

  // Label colours identify materials in the slice images, so they must be unambiguous.
  for (size_t i = 0; i < p.materials.size(); ++i) {
    const Material& m = p.materials[i];
    const std::vector<std::string> path{"materials", role_name(m.role), "label"};
    if (m.label == std::array<unsigned char, 3>{0, 0, 0})
      validator.error(path, "0 0 0 is the background colour of the slice images");
    for (size_t j = 0; j < i; ++j) {
      const Material& other = p.materials[j];
      if (other.label != m.label) continue;
      // Blame the label set by the more derived file: that is the edit that made the clash.
      const std::vector<std::string> other_path{"materials", role_name(other.role), "label"};
      const bool blame_other = validator.origin_index(other_path) < validator.origin_index(path);
      validator.error(blame_other ? other_path : path,
                      rgb_text(m.label) + " is also the label of materials." +
                          role_name(blame_other ? m.role : other.role) +
                          "; label colours must be distinct");
    }
  }

  if (const Value* model = get("mapping.reflectance_model")) {
    p.reflectance_model =
        model->text == "monte-carlo" ? ReflectanceModel::MonteCarlo : ReflectanceModel::ElekEq4;
    p.mixture_levels = static_cast<int>(get("mapping.mixture_levels")->numbers[0]);
  }
  // A base profile is loaded to be calibrated, which rebuilds the table: reading it would only
  // make a stale or missing table an error where none is needed.
  if (use == ProfileUse::Print) {
    const std::vector<std::string> key{"mapping", "table"};
    const fs::path& origin = validator.origin(key);
    fs::path table = get("mapping.table")->text;
    if (table.is_relative()) table = origin.parent_path() / table;
    std::error_code ec;
    if (!fs::is_regular_file(table, ec))
      fail(origin, "mapping.table",
           "table file '" + table.string() + "' not found (relative to the profile's folder)");
    try {
      p.cmykw = read_cmykw_table(table);
    } catch (const std::exception& e) {
      fail(origin, "mapping.table", e.what());
    }
    const auto n = static_cast<size_t>(p.cmykw.size);
    if (p.cmykw.size < 2 || p.cmykw.nodes.size() != n * n * n)
      fail(origin, "mapping.table",
           "table file '" + table.string() + "' has " + std::to_string(p.cmykw.nodes.size()) +
               " nodes for size " + std::to_string(p.cmykw.size));
    // The curve the table was built with, so the gamut agrees with the mapping: the nearest
    // layer (the calibrated profile) that names one, relative to that layer's file.
    for (const Layer& layer : chain) {
      const auto calibration = layer.doc.find("calibration");
      if (calibration == layer.doc.end() || !calibration->is_object()) continue;
      const auto curve = calibration->find("reflectance_curve");
      if (curve == calibration->end() || !curve->is_string()) continue;
      fs::path file = curve->get<std::string>();
      if (file.is_relative()) file = layer.path.parent_path() / file;
      try {
        const ReflectanceCurveRows rows = read_reflectance_curve_tsv(file);
        for (size_t i = 0; i < rows.albedo.size(); ++i)
          p.reflectance_curve.emplace_back(rows.albedo[i], rows.reflectance[i]);
      } catch (const std::exception& e) {
        fail(layer.path, "calibration.reflectance_curve", e.what());
      }
      break;
    }
    // The pair gamut of thin walls: from the nearest layer that names one (it depends on the
    // materials, not on the table).
    for (const Layer& layer : chain) {
      const auto calibration = layer.doc.find("calibration");
      if (calibration == layer.doc.end() || !calibration->is_object()) continue;
      const auto pairs = calibration->find("pair_gamut");
      if (pairs == calibration->end()) continue;
      if (!pairs->is_string()) fail(layer.path, "calibration.pair_gamut", "expected a file name");
      fs::path file = pairs->get<std::string>();
      if (file.is_relative()) file = layer.path.parent_path() / file;
      try {
        p.pair_gamut = read_pair_gamut_tsv(file);
      } catch (const std::exception& e) {
        fail(layer.path, "calibration.pair_gamut", e.what());
      }
      break;
    }
    // The gamut calibration stored with the table: only from the layer that names the table,
    // so a derived profile with its own table never inherits a gamut of another one's.
    for (const Layer& layer : chain) {
      const auto mapping = layer.doc.find("mapping");
      const bool names_table =
          mapping != layer.doc.end() && mapping->is_object() && mapping->contains("table");
      const auto calibration = layer.doc.find("calibration");
      const bool has_calibration = calibration != layer.doc.end() && calibration->is_object();
      const auto gamut = has_calibration ? calibration->find("gamut") : layer.doc.end();
      const bool names_gamut = has_calibration && gamut != calibration->end();
      if (!names_table && !names_gamut) continue;
      if (names_gamut) {
        if (!gamut->is_string()) fail(layer.path, "calibration.gamut", "expected a file name");
        fs::path file = gamut->get<std::string>();
        if (file.is_relative()) file = layer.path.parent_path() / file;
        try {
          p.gamut = read_gamut_tsv(file);
        } catch (const std::exception& e) {
          fail(layer.path, "calibration.gamut", e.what());
        }
      }
      // The halftone coverage the table was built with, from the same layer.
      const auto coverage =
          has_calibration ? calibration->find("halftone_coverage") : layer.doc.end();
      if (has_calibration && coverage != calibration->end()) {
        if (!coverage->is_string())
          fail(layer.path, "calibration.halftone_coverage", "expected a file name");
        fs::path file = coverage->get<std::string>();
        if (file.is_relative()) file = layer.path.parent_path() / file;
        try {
          p.coverage = read_halftone_coverage_tsv(file);
        } catch (const std::exception& e) {
          fail(layer.path, "calibration.halftone_coverage", e.what());
        }
      }
      break;
    }
  }
  return p;
}

// The loaded file's chain and the document its layers merge into, the root's keys first
// overridden by each more derived file in turn.
json merge_chain(const std::vector<Layer>& chain) {
  json merged = chain.back().doc;
  for (size_t i = chain.size() - 1; i-- > 0;) deep_merge(merged, chain[i].doc);
  return merged;
}

// A JSON value on one line, with the spacing the profiles are written in ("[0, 255, 255]").
std::string compact_json(const json& v) {
  if (v.is_array() || v.is_object()) {
    std::string out(1, v.is_array() ? '[' : '{');
    bool first = true;
    for (auto it = v.begin(); it != v.end(); ++it) {
      if (!first) out += ", ";
      first = false;
      if (v.is_object()) out += json_text(json(it.key())) + ": ";
      out += compact_json(*it);
    }
    return out + (v.is_array() ? ']' : '}');
  }
  return json_text(v);
}

// Collects the leaves of `obj` in schema order, so that `show` reads like the documentation
// (and like the shipped files) rather than in nlohmann's alphabetical order.
class LeafCollector {
 public:
  LeafCollector(const Validator& validator, const std::vector<Layer>& chain)
      : validator_(validator), chain_(chain) {}

  std::vector<ProfileValue> run(const json& merged) {
    std::vector<std::string> path;
    walk(merged, "", Kind::Object, path);
    return std::move(values_);
  }

 private:
  void leaf(const json& v, const std::vector<std::string>& path) {
    values_.push_back(
        {join_path(path), compact_json(v), chain_[validator_.origin_index(path)].path});
  }

  void walk(const json& obj, const std::string& pattern, Kind kind,
            std::vector<std::string>& path) {
    if (kind == Kind::FreeObject) {
      if (obj.empty()) leaf(obj, path);
      for (auto it = obj.begin(); it != obj.end(); ++it) {
        path.push_back(it.key());
        if (it->is_object())
          walk(*it, "", Kind::FreeObject, path);
        else
          leaf(*it, path);
        path.pop_back();
      }
      return;
    }
    if (kind == Kind::RoleMap) {
      for (MaterialRole r : kRoles) {
        auto it = obj.find(role_name(r));
        if (it == obj.end()) continue;
        path.emplace_back(role_name(r));
        walk(*it, pattern + ".*", Kind::Object, path);
        path.pop_back();
      }
      return;
    }
    for (const auto& [def, name] : children_of(pattern)) {
      auto it = obj.find(name);
      if (it == obj.end()) continue;
      path.push_back(name);
      if (def->kind == Kind::Object || def->kind == Kind::RoleMap || def->kind == Kind::FreeObject)
        walk(*it, def->key, def->kind, path);
      else
        leaf(*it, path);
      path.pop_back();
    }
  }

  const Validator& validator_;
  const std::vector<Layer>& chain_;
  std::vector<ProfileValue> values_;
};

// The Need::Print keys that `obj` lacks, "*" standing for each material present; within an
// absent object only the object is named, as the loader would.
void collect_missing_for_print(const json& obj, const std::string& pattern, Kind kind,
                               std::vector<std::string>& path, std::vector<std::string>& out) {
  if (kind == Kind::RoleMap) {
    for (MaterialRole r : kRoles) {
      auto it = obj.find(role_name(r));
      if (it == obj.end() || !it->is_object()) continue;
      path.emplace_back(role_name(r));
      collect_missing_for_print(*it, pattern + ".*", Kind::Object, path, out);
      path.pop_back();
    }
    return;
  }
  for (const auto& [def, name] : children_of(pattern)) {
    auto it = obj.find(name);
    path.push_back(name);
    if (it == obj.end()) {
      if (def->need == Need::Print) out.push_back(join_path(path));
    } else if ((def->kind == Kind::Object || def->kind == Kind::RoleMap) && it->is_object()) {
      collect_missing_for_print(*it, def->key, def->kind, path, out);
    }
    path.pop_back();
  }
}

// "it lacks a, b and c, which ...": what a base needs before it can print.
std::string lacking_text(const std::vector<std::string>& keys) {
  std::string list;
  for (size_t i = 0; i < keys.size(); ++i)
    list += (i == 0 ? "" : i + 1 == keys.size() ? " and " : ", ") + keys[i];
  return "it lacks " + list +
         ", which 'unscatter calibrate' writes into a profile that inherits it";
}

std::string format_short(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", v);
  return buffer;
}

}  // namespace

PrinterProfile load_profile(const fs::path& path, const std::vector<fs::path>& dirs,
                            ProfileUse use) {
  const std::vector<Layer> chain = load_chain(path, dirs);
  Validator validator(chain, use);
  validator.run(merge_chain(chain));
  return build_profile(chain, validator, use);
}

ResolvedProfile resolve_profile(const fs::path& path, const std::vector<fs::path>& dirs) {
  const std::vector<Layer> chain = load_chain(path, dirs);
  const json merged = merge_chain(chain);
  ResolvedProfile out;
  for (const Layer& layer : chain) out.chain.push_back(layer.path);
  out.has_mapping = merged.contains("mapping");

  // As a base first: that is what every profile must be, and it is what show reports from.
  Validator base(chain, ProfileUse::Base);
  base.run(merged);
  out.profile = build_profile(chain, base, ProfileUse::Base);
  out.values = LeafCollector(base, chain).run(merged);
  std::vector<std::string> key_path;
  collect_missing_for_print(merged, "", Kind::Object, key_path, out.missing_for_print);
  // As build_profile finds it: relative to the file that sets the key, not the loaded file.
  if (const auto it = base.values().find("mapping.table"); it != base.values().end()) {
    out.table_file = it->second.text;
    if (out.table_file.is_relative())
      out.table_file = base.origin({"mapping", "table"}).parent_path() / out.table_file;
  }
  try {
    Validator print(chain, ProfileUse::Print);
    print.run(merged);
    out.profile = build_profile(chain, print, ProfileUse::Print);
    out.printable = true;
  } catch (const ProfileError& e) {
    out.print_error = e.what();
  }
  return out;
}

std::string why_not_printable(const ResolvedProfile& r) {
  if (r.printable) return {};
  if (r.has_mapping || r.missing_for_print.empty() || r.chain.empty()) return r.print_error;
  return one_line(r.chain.front().string() +
                  ": a base profile, not printable: " + lacking_text(r.missing_for_print));
}

std::string describe_resolved_profile(const ResolvedProfile& r) {
  // Files by name, unless the chain has two of one name (a user file shadowing the shipped
  // file it inherits): then by path, so that no value is attributed ambiguously.
  bool names_unique = true;
  for (size_t i = 0; i < r.chain.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (r.chain[i].filename() == r.chain[j].filename()) names_unique = false;
  const auto file_label = [&](const fs::path& p) {
    return names_unique ? p.filename().string() : p.string();
  };

  const PrinterProfile& p = r.profile;
  std::ostringstream out;
  out << p.id << ": " << p.name << "\n";
  out << "inherits chain (each file overrides those below it):\n";
  size_t label_width = 0;
  for (const auto& file : r.chain) label_width = std::max(label_width, file_label(file).size());
  for (const auto& file : r.chain) {
    const std::string label = file_label(file);
    out << "  " << label;
    if (names_unique) out << std::string(label_width - label.size() + 2, ' ') << file.string();
    out << "\n";
  }
  // A profile with a mapping claims to print, so its failure is an error, not a base's gap.
  out << "printable: ";
  if (r.printable)
    out << "yes";
  else if (r.has_mapping || r.missing_for_print.empty())
    out << "no, broken: " << r.print_error;
  else
    out << "no, a base profile to inherit or calibrate: " << lacking_text(r.missing_for_print);
  out << "\n";

  out << "values (each from the most derived file that sets it):\n";
  // Align the sources, but let an outlier such as the recorded command run long rather than
  // push every other line far to the right.
  constexpr size_t kMaxColumn = 56;
  size_t column = 0;
  for (const auto& v : r.values) {
    const size_t width = v.key.size() + 3 + v.value.size();
    if (width <= kMaxColumn) column = std::max(column, width);
  }
  for (const auto& v : r.values) {
    const std::string text = v.key + " = " + v.value;
    out << "  " << text << std::string(text.size() < column ? column - text.size() + 3 : 3, ' ')
        << "(" << file_label(v.source) << ")\n";
  }

  out << "derived:\n";
  out << "  printer voxel = " << format_short(p.pitch_x_mm()) << " x "
      << format_short(p.pitch_y_mm()) << " x " << format_short(p.layer_mm) << " mm ("
      << format_short(p.dpi_x) << " x " << format_short(p.dpi_y) << " dpi, "
      << format_short(p.layer_mm * 1000.0) << " um layers)\n";
  out << "  solution voxel = " << format_short(p.solution_voxel_mm())
      << " mm (the coarsest printer axis)\n";
  out << "  tray = " << format_short(p.tray_mm[0]) << " x " << format_short(p.tray_mm[1]) << " x "
      << format_short(p.tray_mm[2]) << " mm, at most "
      << static_cast<long long>(std::floor(p.tray_mm[2] / p.layer_mm + 1e-9)) << " layers\n";
  if (r.printable)
    out << "  mapping table = " << r.table_file.lexically_normal().string() << " (" << p.cmykw.size
        << "^3 nodes, "
        << (p.reflectance_model == ReflectanceModel::MonteCarlo ? "monte-carlo" : "elek2017-eq4")
        << ", " << p.mixture_levels << " mixture levels)\n";
  return out.str();
}

}  // namespace unscatter
