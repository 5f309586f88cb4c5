#include "formats/profile_json.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <optional>
#include <sstream>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/common/error.h"
#include "tests/test_support.h"

namespace unscatter {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::ScopedEnv;
using testing::TempDir;
using testing::write_file;

void write_json(const fs::path& path, const json& doc) {
  write_file(path, doc.dump(2));
}

// The smallest valid table (formats/cmykw_table_io.h): 2^3 nodes, all white. Written here so
// these tests do not depend on write_cmykw_table.
void write_table(const fs::path& path) {
  std::string text = "# test table\nsize 2\n";
  for (int i = 0; i < 8; ++i) text += "0 0 0 0 1\n";
  write_file(path, text);
}

json base_materials() {
  auto material = [](const char* name, std::vector<int> label) {
    return json{{"name", name}, {"label", label}, {"sigma_t", "6 9 24 1/mm"}, {"g", 0.4}};
  };
  return json{{"cyan", material("VeroCyan-V", {0, 255, 255})},
              {"magenta", material("VeroMagenta-V", {255, 0, 255})},
              {"yellow", material("VeroYellow-V", {255, 255, 0})},
              {"black", material("VeroBlack", {64, 64, 64})},
              {"white", material("VeroPureWhite", {255, 255, 255})},
              {"clear", material("VeroClear", {128, 128, 255})}};
}

// A complete base profile: everything but albedos and mapping.
json base_profile() {
  return json{{"id", "base"},
              {"name", "Test base"},
              {"vendor", "Test"},
              {"tray", "490 x 390 x 200 mm"},
              {"resolution", "600 x 300 dpi"},
              {"layer_thickness", "27 um"},
              {"clear_coat", "0.12 mm"},
              {"max_colors_per_slice", 6},
              {"index_of_refraction", 1.5},
              {"materials", base_materials()}};
}

// A complete printable profile whose table is "table.tsv" beside it.
json print_profile() {
  json doc = base_profile();
  doc["id"] = "printable";
  for (auto& [role, m] : doc["materials"].items()) m["albedo"] = {0.9, 0.8, 0.7};
  doc["mapping"] = {
      {"reflectance_model", "elek2017-eq4"}, {"mixture_levels", 14}, {"table", "table.tsv"}};
  doc["calibration"] = {{"command", "unscatter calibrate base"}, {"seed", 0}, {"any", {1, 2}}};
  return doc;
}

// Loads `path` expecting a ProfileError; returns its message after checking it is one line
// and names the file and every fragment in `expected`.
std::string expect_error(const fs::path& path, const std::vector<std::string>& expected,
                         ProfileUse use = ProfileUse::Print, const std::string& file_name = {},
                         const std::vector<fs::path>& dirs = {}) {
  std::string message;
  try {
    load_profile(path, dirs, use);
    ADD_FAILURE() << "no ProfileError for " << path;
    return {};
  } catch (const ProfileError& e) {
    message = e.what();
  }
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  const std::string file = file_name.empty() ? path.filename().string() : file_name;
  EXPECT_NE(message.find(file + ": "), std::string::npos) << "file not named: " << message;
  for (const auto& fragment : expected)
    EXPECT_NE(message.find(fragment), std::string::npos)
        << "'" << fragment << "' not in: " << message;
  return message;
}

// One rule violated per case: a mutation of the printable profile and what the message says.
struct BadCase {
  const char* name;
  std::function<void(json&)> mutate;
  std::vector<std::string> expected;  // fragments of the message, the key path first
  // Shown by gtest (and ctest) instead of the parameter's bytes.
  friend void PrintTo(const BadCase& c, std::ostream* os) { *os << c.name; }
};

class BadProfile : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadProfile, ThrowsOneLineNamingFileAndKey) {
  TempDir dir;
  json doc = print_profile();
  GetParam().mutate(doc);
  write_table(dir.path / "table.tsv");
  write_json(dir.path / "bad.json", doc);
  expect_error(dir.path / "bad.json", GetParam().expected);
}

const BadCase kBadCases[] = {
    {"UnknownTopLevelKey",
     [](json& d) { d["trayy"] = "1 x 1 x 1 mm"; },
     {"trayy: unknown key", "did you mean 'tray'"}},
    {"UnknownTopLevelKeyListsKnown",
     [](json& d) { d["colour"] = 1; },
     {"colour: unknown key", "known keys:", "layer_thickness"}},
    {"UnknownNestedKey",
     [](json& d) { d["materials"]["cyan"]["sigmat"] = "1 1 1 1/mm"; },
     {"materials.cyan.sigmat: unknown key", "did you mean 'sigma_t'"}},
    {"UnknownMappingKey",
     [](json& d) { d["mapping"]["levels"] = 3; },
     {"mapping.levels: unknown key"}},
    {"UnknownMaterialRole",
     [](json& d) { d["materials"]["cyn"] = d["materials"]["cyan"]; },
     {"materials.cyn: unknown material role", "did you mean 'cyan'"}},
    {"MissingUnit",
     [](json& d) { d["layer_thickness"] = "27"; },
     {"layer_thickness: expected a length in mm", "missing unit"}},
    {"BareNumber", [](json& d) { d["clear_coat"] = 0.12; }, {"clear_coat:", "bare number"}},
    {"UnknownUnit",
     [](json& d) { d["tray"] = "490 x 390 x 200 furlong"; },
     {"tray:", "'furlong' is not a unit"}},
    {"WrongUnitKind",
     [](json& d) { d["materials"]["cyan"]["sigma_t"] = "6 9 24 mm"; },
     {"materials.cyan.sigma_t: expected 3 values in 1/mm", "mm is a length unit"}},
    {"WrongUnitKindResolution",
     [](json& d) { d["resolution"] = "600 x 300 mm"; },
     {"resolution: expected 2 values in dpi"}},
    {"WrongCount",
     [](json& d) { d["materials"]["cyan"]["sigma_t"] = "6 9 mm"; },
     {"materials.cyan.sigma_t: expected 3 values in 1/mm, got '6 9 mm'"}},
    {"WrongCountTray", [](json& d) { d["tray"] = "490 x 390 mm"; }, {"tray:", "2 values"}},
    {"NotANumber",
     [](json& d) { d["tray"] = "490 x abc x 200 mm"; },
     {"tray:", "'abc' is not a number"}},
    {"ZeroTray",
     [](json& d) { d["tray"] = "490 x 0 x 200 mm"; },
     {"tray: 0 mm is out of range (must be > 0)"}},
    {"ZeroLayer",
     [](json& d) { d["layer_thickness"] = "0 um"; },
     {"layer_thickness:", "out of range"}},
    {"NegativeResolution",
     [](json& d) { d["resolution"] = "-600 x 300 dpi"; },
     {"resolution:", "out of range"}},
    {"NegativeClearCoat",
     [](json& d) { d["clear_coat"] = "-0.1 mm"; },
     {"clear_coat:", "must be >= 0"}},
    {"NegativeSigmaT",
     [](json& d) { d["materials"]["white"]["sigma_t"] = "-6 9 24 1/mm"; },
     {"materials.white.sigma_t: -6 1/mm is out of range"}},
    {"AlbedoAboveOne",
     [](json& d) {
       d["materials"]["magenta"]["albedo"] = {1.2, 0.5, 0.5};
     },
     {"materials.magenta.albedo: 1.2 is out of range (must be in [0, 1])"}},
    {"AlbedoWrongCount",
     [](json& d) {
       d["materials"]["magenta"]["albedo"] = {0.5, 0.5};
     },
     {"materials.magenta.albedo: expected an array of 3 numbers"}},
    {"GOutOfRange",
     [](json& d) { d["materials"]["yellow"]["g"] = 1.0; },
     {"materials.yellow.g: 1 is out of range (must be in (-1, 1))"}},
    {"GArrayOutOfRange",
     [](json& d) {
       d["materials"]["yellow"]["g"] = {0.4, 0.4, -1.5};
     },
     {"materials.yellow.g:", "out of range"}},
    {"GNotNumber",
     [](json& d) { d["materials"]["yellow"]["g"] = "0.4"; },
     {"materials.yellow.g: expected a number or an array of 3 numbers"}},
    {"MaxColorsTooMany",
     [](json& d) { d["max_colors_per_slice"] = 17; },
     {"max_colors_per_slice: 17 is out of range"}},
    {"MaxColorsNotInteger",
     [](json& d) { d["max_colors_per_slice"] = 6.5; },
     {"max_colors_per_slice: expected an integer"}},
    {"IorOutOfRange",
     [](json& d) { d["index_of_refraction"] = 0.9; },
     {"index_of_refraction: 0.9 is out of range (must be in [1, 3])"}},
    {"LabelAbove255",
     [](json& d) {
       d["materials"]["black"]["label"] = {64, 64, 256};
     },
     {"materials.black.label: 256 is out of range"}},
    {"LabelNotInteger",
     [](json& d) {
       d["materials"]["black"]["label"] = {64, 64, 64.5};
     },
     {"materials.black.label: expected an array of 3 integers"}},
    {"DisplaySrgbNegative",
     [](json& d) {
       d["materials"]["black"]["display_srgb"] = {-1, 0, 0};
     },
     {"materials.black.display_srgb:", "out of range"}},
    {"MissingRole", [](json& d) { d["materials"].erase("clear"); }, {"materials.clear: missing"}},
    {"MissingMaterialName",
     [](json& d) { d["materials"]["cyan"].erase("name"); },
     {"materials.cyan.name: missing"}},
    {"EmptyMaterialName",
     [](json& d) { d["materials"]["cyan"]["name"] = ""; },
     {"materials.cyan.name: must not be empty"}},
    {"DuplicateLabels",
     [](json& d) {
       d["materials"]["white"]["label"] = {0, 255, 255};
     },
     {"materials.white.label: 0 255 255 is also the label of materials.cyan", "distinct"}},
    {"LabelIsBackground",
     [](json& d) {
       d["materials"]["black"]["label"] = {0, 0, 0};
     },
     {"materials.black.label: 0 0 0 is the background"}},
    {"MissingTable",
     [](json& d) { d["mapping"]["table"] = "missing.tsv"; },
     {"mapping.table:", "missing.tsv", "not found"}},
    {"MissingMapping",
     [](json& d) { d.erase("mapping"); },
     {"mapping: missing", "unscatter calibrate"}},
    {"MissingAlbedo",
     [](json& d) { d["materials"]["black"].erase("albedo"); },
     {"materials.black.albedo: missing"}},
    {"BadReflectanceModel",
     [](json& d) { d["mapping"]["reflectance_model"] = "elek"; },
     {"mapping.reflectance_model: expected one of 'elek2017-eq4', 'monte-carlo'"}},
    {"MixtureLevelsTooFew",
     [](json& d) { d["mapping"]["mixture_levels"] = 1; },
     {"mapping.mixture_levels: 1 is out of range (must be >= 2)"}},
    {"MissingId", [](json& d) { d.erase("id"); }, {"id: missing"}},
    {"BadId", [](json& d) { d["id"] = "J750 ref"; }, {"id: 'J750 ref' is not a valid id"}},
    {"NameNotString", [](json& d) { d["name"] = 5; }, {"name: expected a string"}},
    {"MaterialsNotObject",
     [](json& d) { d["materials"] = json::array(); },
     {"materials: expected an object"}},
    {"CalibrationNotObject",
     [](json& d) { d["calibration"] = "seed 0"; },
     {"calibration: expected an object"}},
    {"InheritsNotString", [](json& d) { d["inherits"] = 3; }, {"inherits: expected the name"}},
};

INSTANTIATE_TEST_SUITE_P(Rules, BadProfile, ::testing::ValuesIn(kBadCases),
                         [](const ::testing::TestParamInfo<BadCase>& param) {
                           return std::string(param.param.name);
                         });

TEST(ProfileJson, GoodProfileLoads) {
  TempDir dir;
  write_table(dir.path / "table.tsv");
  write_json(dir.path / "good.json", print_profile());
  const PrinterProfile p = load_profile(dir.path / "good.json", {}, ProfileUse::Print);
  EXPECT_EQ(p.id, "printable");
  EXPECT_EQ(p.source, dir.path / "good.json");
  EXPECT_EQ(p.cmykw.size, 2);
  ASSERT_EQ(p.cmykw.nodes.size(), 8u);
  EXPECT_FLOAT_EQ(p.cmykw.nodes[7][4], 1.0f);
  EXPECT_EQ(p.mixture_levels, 14);
  EXPECT_EQ(p.reflectance_model, ReflectanceModel::ElekEq4);
  ASSERT_EQ(p.materials.size(), 6u);
  // Materials come in role order, whatever the order of the JSON keys.
  for (int i = 0; i < 6; ++i) EXPECT_EQ(p.material_index(static_cast<MaterialRole>(i)), i);
  EXPECT_DOUBLE_EQ(p.material(MaterialRole::Magenta).albedo.y, 0.8);
}

TEST(ProfileJson, JsonSyntaxError) {
  TempDir dir;
  write_file(dir.path / "broken.json", "{\n  \"id\": \"x\",\n  \"name\" \"y\"\n}\n");
  const std::string message =
      expect_error(dir.path / "broken.json", {"JSON syntax error at line 3"});
  EXPECT_NE(message.find("column"), std::string::npos) << message;
}

TEST(ProfileJson, EmptyFileIsSyntaxError) {
  TempDir dir;
  write_file(dir.path / "empty.json", "");
  expect_error(dir.path / "empty.json", {"JSON syntax error"});
}

TEST(ProfileJson, TopLevelNotObject) {
  TempDir dir;
  write_file(dir.path / "list.json", "[1, 2]");
  expect_error(dir.path / "list.json", {"expected a JSON object"});
}

TEST(ProfileJson, DuplicateKey) {
  TempDir dir;
  write_file(dir.path / "dup.json",
             "{\"materials\": {\"cyan\": {\"g\": 0.4, \"g\": 0.5}}, \"id\": \"x\"}");
  expect_error(dir.path / "dup.json", {"materials.cyan.g: key appears more than once"});
}

TEST(ProfileJson, UnreadableFile) {
  TempDir dir;
  expect_error(dir.path / "absent.json", {"cannot read profile"});
}

TEST(ProfileJson, InheritsCycle) {
  TempDir dir;
  json a = print_profile();
  a["inherits"] = "b";
  write_json(dir.path / "a.json", a);
  write_json(dir.path / "b.json", json{{"inherits", "a"}});
  expect_error(dir.path / "a.json", {"a.json: inherits: cycle a -> b -> a"});
}

TEST(ProfileJson, InheritsItselfIsSkipped) {
  // A file never resolves to itself, so "a" inheriting "a" looks elsewhere and fails to find it.
  TempDir dir;
  json a = print_profile();
  a["inherits"] = "a";
  write_json(dir.path / "a.json", a);
  expect_error(dir.path / "a.json", {"inherits: parent profile 'a' not found"});
}

TEST(ProfileJson, MissingParent) {
  TempDir dir;
  json child{{"inherits", "nonexistent"}, {"id", "child"}};
  write_json(dir.path / "child.json", child);
  expect_error(dir.path / "child.json",
               {"inherits: parent profile 'nonexistent' not found", "nonexistent.json"});
}

TEST(ProfileJson, ErrorNamesTheFileThatSetsTheKey) {
  TempDir dir;
  json base = base_profile();
  base["materials"]["cyan"]["sigma_t"] = "6 9 24 mm";
  write_json(dir.path / "parent.json", base);
  write_json(dir.path / "child.json", json{{"inherits", "parent"}, {"id", "child"}});
  expect_error(dir.path / "child.json", {"materials.cyan.sigma_t:"}, ProfileUse::Base,
               "parent.json");

  // A missing key is in no file: the loaded profile is named.
  json parent = base_profile();
  parent["materials"]["cyan"].erase("g");
  write_json(dir.path / "parent.json", parent);
  expect_error(dir.path / "child.json", {"materials.cyan.g: missing"}, ProfileUse::Base);
}

TEST(ProfileJson, DuplicateLabelBlamesTheOverridingFile) {
  TempDir dir;
  write_json(dir.path / "parent.json", base_profile());
  // The child changes cyan (first in role order) to white's label: cyan is the culprit.
  json child{{"inherits", "parent"}, {"materials", {{"cyan", {{"label", {255, 255, 255}}}}}}};
  write_json(dir.path / "child.json", child);
  expect_error(dir.path / "child.json",
               {"materials.cyan.label: 255 255 255 is also the label of materials.white"},
               ProfileUse::Base);
}

TEST(ProfileJson, ThreeLayerChain) {
  TempDir dir;
  const fs::path shipped = dir.path / "shipped";
  const fs::path user = dir.path / "user";
  write_json(shipped / "base.json", base_profile());

  json vendor{{"inherits", "base"},
              {"id", "vendor"},
              {"name", "Vendor printer"},
              {"layer_thickness", "16 um"},
              {"materials", json::object()},
              {"mapping",
               {{"reflectance_model", "monte-carlo"},
                {"mixture_levels", 8},
                {"table", "vendor.data/table.tsv"}}}};
  for (const char* role : {"cyan", "magenta", "yellow", "black", "white", "clear"})
    vendor["materials"][role] = {{"albedo", {0.5, 0.6, 0.7}}, {"g", {0.3, 0.3, 0.3}}};
  write_json(shipped / "vendor.json", vendor);
  write_table(shipped / "vendor.data" / "table.tsv");

  json mine{{"inherits", "vendor"},
            {"id", "mine"},
            {"name", "My printer"},
            {"materials", {{"cyan", {{"label", {10, 200, 200}}, {"g", 0.5}}}}}};
  write_json(user / "mine.json", mine);

  // The user's folder lacks "vendor", so it comes from the profile folders; "base" is found
  // beside vendor.json.
  const PrinterProfile p = load_profile(user / "mine.json", {shipped}, ProfileUse::Print);
  EXPECT_EQ(p.id, "mine");
  EXPECT_EQ(p.name, "My printer");
  EXPECT_EQ(p.vendor, "Test");            // from base
  EXPECT_DOUBLE_EQ(p.tray_mm[0], 490.0);  // from base
  EXPECT_DOUBLE_EQ(p.layer_mm, 0.016);    // vendor overrides base
  EXPECT_EQ(p.reflectance_model, ReflectanceModel::MonteCarlo);
  EXPECT_EQ(p.mixture_levels, 8);
  EXPECT_EQ(p.cmykw.size, 2);  // relative to vendor.json's folder
  const Material& cyan = p.material(MaterialRole::Cyan);
  EXPECT_EQ(cyan.name, "VeroCyan-V");  // base, untouched by the deep merge
  EXPECT_EQ(cyan.label, (std::array<unsigned char, 3>{10, 200, 200}));  // user
  EXPECT_DOUBLE_EQ(cyan.albedo.z, 0.7);                                 // vendor
  EXPECT_DOUBLE_EQ(cyan.g.x, 0.5);  // user's scalar replaces vendor's array
  EXPECT_DOUBLE_EQ(cyan.g.z, 0.5);
  EXPECT_DOUBLE_EQ(p.material(MaterialRole::Magenta).g.y, 0.3);  // vendor
  EXPECT_EQ(p.material(MaterialRole::Magenta).label, (std::array<unsigned char, 3>{255, 0, 255}));
  EXPECT_DOUBLE_EQ(cyan.sigma_t.z, 24.0);

  // The vendor layer alone is a base for Base use without needing its table.
  fs::remove(shipped / "vendor.data" / "table.tsv");
  EXPECT_NO_THROW(load_profile(user / "mine.json", {shipped}, ProfileUse::Base));
  expect_error(user / "mine.json", {"mapping.table:", "not found"}, ProfileUse::Print,
               "vendor.json", {shipped});
}

TEST(ProfileJson, ParentInOwnFolderWinsOverDirs) {
  TempDir dir;
  json near = base_profile();
  near["vendor"] = "near";
  json far = base_profile();
  far["vendor"] = "far";
  write_json(dir.path / "a" / "base.json", near);
  write_json(dir.path / "b" / "base.json", far);
  write_json(dir.path / "a" / "child.json", json{{"inherits", "base"}, {"id", "child"}});
  EXPECT_EQ(load_profile(dir.path / "a" / "child.json", {dir.path / "b"}, ProfileUse::Base).vendor,
            "near");
}

TEST(ProfileJson, UnitConversion) {
  TempDir dir;
  write_table(dir.path / "table.tsv");
  auto load_with = [&](const std::function<void(json&)>& mutate) {
    json doc = print_profile();
    mutate(doc);
    write_json(dir.path / "units.json", doc);
    return load_profile(dir.path / "units.json", {}, ProfileUse::Print);
  };
  for (const char* layer :
       {"0.027 mm", "27 um", "27 \xC2\xB5m", "0.0027 cm", "0.000027 m", "0.027mm", "  27   um  "}) {
    SCOPED_TRACE(layer);
    EXPECT_NEAR(load_with([&](json& d) { d["layer_thickness"] = layer; }).layer_mm, 0.027, 1e-12);
  }
  const PrinterProfile inches = load_with([](json& d) { d["tray"] = "1 x 2 x 3 in"; });
  EXPECT_DOUBLE_EQ(inches.tray_mm[0], 25.4);
  EXPECT_DOUBLE_EQ(inches.tray_mm[1], 50.8);
  EXPECT_DOUBLE_EQ(inches.tray_mm[2], 76.2);
  const PrinterProfile compact = load_with([](json& d) { d["tray"] = "490x390x200 mm"; });
  EXPECT_DOUBLE_EQ(compact.tray_mm[1], 390.0);
  const PrinterProfile spaces = load_with([](json& d) { d["tray"] = "0.49 0.39 0.2 m"; });
  EXPECT_DOUBLE_EQ(spaces.tray_mm[2], 200.0);
  const PrinterProfile per_cm =
      load_with([](json& d) { d["materials"]["cyan"]["sigma_t"] = "60 90 240 1/cm"; });
  EXPECT_NEAR(per_cm.material(MaterialRole::Cyan).sigma_t.x, 6.0, 1e-12);
  EXPECT_NEAR(per_cm.material(MaterialRole::Cyan).sigma_t.z, 24.0, 1e-12);
  const PrinterProfile res = load_with([](json& d) { d["resolution"] = "600 x 1200 dpi"; });
  EXPECT_DOUBLE_EQ(res.dpi_y, 1200.0);
  EXPECT_DOUBLE_EQ(res.solution_voxel_mm(), 25.4 / 600.0);
}

TEST(ProfileJson, ShippedBaseLoadsAsBaseOnly) {
  const fs::path dir = testing::source_dir() / "driver" / "profiles";
  const PrinterProfile p = load_profile(dir / "polyjet-base.json", {dir}, ProfileUse::Base);
  EXPECT_EQ(p.id, "polyjet-base");
  EXPECT_EQ(p.vendor, "Stratasys");
  EXPECT_DOUBLE_EQ(p.tray_mm[0], 490.0);
  EXPECT_DOUBLE_EQ(p.dpi_x, 600.0);
  EXPECT_DOUBLE_EQ(p.dpi_y, 300.0);
  EXPECT_NEAR(p.layer_mm, 0.027, 1e-12);
  EXPECT_DOUBLE_EQ(p.clear_coat_mm, 0.12);
  EXPECT_EQ(p.max_colors_per_slice, 6);
  EXPECT_DOUBLE_EQ(p.index_of_refraction, 1.5);
  EXPECT_DOUBLE_EQ(p.solution_voxel_mm(), 25.4 / 300.0);
  EXPECT_EQ(p.material(MaterialRole::Cyan).name, "VeroCyan-V");
  EXPECT_EQ(p.material(MaterialRole::Cyan).display_srgb, (std::array<int, 3>{0, 90, 158}));
  EXPECT_EQ(p.material(MaterialRole::White).name, "VeroPureWhite");
  EXPECT_DOUBLE_EQ(p.material(MaterialRole::Black).sigma_t.y, 9.0);
  EXPECT_DOUBLE_EQ(p.material(MaterialRole::Clear).albedo.x, 0.0);
  EXPECT_DOUBLE_EQ(p.material(MaterialRole::Clear).sigma_t.x, 0.001);

  const std::string message =
      expect_error(dir / "polyjet-base.json", {"albedo: missing"}, ProfileUse::Print);
  EXPECT_NE(message.find("unscatter calibrate"), std::string::npos) << message;
}

TEST(ProfileJson, FindProfile) {
  TempDir dir;
  write_json(dir.path / "a" / "p.json", base_profile());
  write_json(dir.path / "b" / "p.json", base_profile());
  const std::vector<fs::path> dirs{dir.path / "a", dir.path / "b"};
  EXPECT_EQ(find_profile("p", dirs), dir.path / "b" / "p.json");  // later folders win
  EXPECT_EQ(find_profile("p.json", dirs), dir.path / "b" / "p.json");
  EXPECT_EQ(find_profile((dir.path / "a" / "p.json").string(), dirs), dir.path / "a" / "p.json");
  try {
    find_profile("nope", dirs);
    FAIL() << "no ProfileError";
  } catch (const ProfileError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("nope.json: profile 'nope' not found"), std::string::npos) << message;
    EXPECT_NE(message.find((dir.path / "a").string()), std::string::npos) << message;
  }
  EXPECT_THROW(find_profile((dir.path / "zz" / "p.json").string(), dirs), ProfileError);
}

TEST(ProfileJson, ListProfiles) {
  TempDir dir;
  write_table(dir.path / "table.tsv");
  write_json(dir.path / "printable.json", print_profile());
  write_json(dir.path / "base.json", base_profile());
  write_file(dir.path / "broken.json", "{");
  write_file(dir.path / "notes.txt", "not a profile");
  const auto list = list_profiles({dir.path, dir.path / "absent"});
  ASSERT_EQ(list.size(), 3u);
  EXPECT_EQ(list[0].id, "base");
  EXPECT_FALSE(list[0].printable);
  EXPECT_EQ(list[0].name, "Test base");
  EXPECT_TRUE(list[0].error.empty());
  EXPECT_EQ(list[1].id, "broken");
  EXPECT_FALSE(list[1].error.empty());
  EXPECT_EQ(list[2].id, "printable");
  EXPECT_TRUE(list[2].printable);
}

TEST(ProfileJson, DefaultDirsEndWithUserConfig) {
  const auto dirs = default_profile_dirs();
  ASSERT_FALSE(dirs.empty());
  EXPECT_EQ(dirs.back().filename(), "profiles");
  EXPECT_NE(dirs.back().string().find("unscatter"), std::string::npos);
}

// ---------------------------------------------------------------------------------------------
// Profile folders (formats/profile_bundle.h)

TEST(ProfileDirs, UserFolderFollowsXdgThenHome) {
  {
    ScopedEnv xdg("XDG_CONFIG_HOME", "/tmp/xdg-test");
    ScopedEnv home("HOME", "/home/someone");
    EXPECT_EQ(user_profile_dir(), fs::path("/tmp/xdg-test/unscatter/profiles"));
  }
  {
    // A relative XDG_CONFIG_HOME is invalid (XDG Base Directory spec) and ignored.
    ScopedEnv xdg("XDG_CONFIG_HOME", "relative/config");
    ScopedEnv home("HOME", "/home/someone");
    EXPECT_EQ(user_profile_dir(), fs::path("/home/someone/.config/unscatter/profiles"));
  }
  {
    ScopedEnv xdg("XDG_CONFIG_HOME", std::nullopt);
    ScopedEnv home("HOME", std::nullopt);
    EXPECT_TRUE(user_profile_dir().empty());
    for (const auto& d : default_profile_dirs()) EXPECT_FALSE(d.empty());
  }
}

TEST(ProfileDirs, OrderIsSourceInstalledSystemEnvUser) {
  TempDir dir;
  ScopedEnv xdg("XDG_CONFIG_HOME", (dir.path / "config").string());
  ScopedEnv extra("UNSCATTER_PROFILE_PATH",
                  (dir.path / "one").string() + "::" + (dir.path / "two").string() + "/");
  const fs::path source = (testing::source_dir() / "driver" / "profiles").lexically_normal();
  const fs::path user = dir.path / "config" / "unscatter" / "profiles";

  // Nothing installed beside the program: a development build, which sees the source tree.
  const fs::path absent = dir.path / "prefix" / "share" / "unscatter" / "profiles";
  const std::vector<fs::path> dev{source,           absent,           system_profile_dir(),
                                  dir.path / "one", dir.path / "two", user};
  EXPECT_EQ(default_profile_dirs(absent), dev);
  EXPECT_EQ(vendor_profile_dirs(absent),
            (std::vector<fs::path>{source, absent, system_profile_dir()}));

  // Installed: the source tree is no longer searched.
  fs::create_directories(absent);
  const std::vector<fs::path> installed{absent, system_profile_dir(), dir.path / "one",
                                        dir.path / "two", user};
  EXPECT_EQ(default_profile_dirs(absent), installed);
  // Installed in /usr: the system folder is that one and is listed once.
  const auto usr = default_profile_dirs(system_profile_dir());
  EXPECT_EQ(std::count(usr.begin(), usr.end(), system_profile_dir()), 1);
  EXPECT_EQ(usr.back(), user);

  // The executable's own bundle: <exe dir>/../share/unscatter/profiles.
  const fs::path exe = fs::read_symlink("/proc/self/exe");
  EXPECT_EQ(
      installed_profile_dir(),
      (exe.parent_path().parent_path() / "share" / "unscatter" / "profiles").lexically_normal());
  EXPECT_EQ(default_profile_dirs(), default_profile_dirs(installed_profile_dir()));
}

// ---------------------------------------------------------------------------------------------
// The committed test bundle (tests/data/profiles/README.md): base and vendor layers in a
// system folder, a user layer in a user folder.

fs::path bundle_dir() {
  return testing::source_dir() / "tests" / "data" / "profiles";
}

std::vector<fs::path> bundle_dirs() {
  return {bundle_dir() / "system", bundle_dir() / "user"};
}

// The value of `key` in show's list and the file name it is attributed to.
std::pair<std::string, std::string> shown(const ResolvedProfile& r, const std::string& key) {
  for (const auto& v : r.values)
    if (v.key == key) return {v.value, v.source.filename().string()};
  ADD_FAILURE() << key << " not shown";
  return {};
}

TEST(ProfileBundle, ThreeLayersResolveAsDocumented) {
  const fs::path mine = find_profile("testjet-mine", bundle_dirs());
  EXPECT_EQ(mine, bundle_dir() / "user" / "testjet-mine.json");
  const ResolvedProfile r = resolve_profile(mine, bundle_dirs());
  EXPECT_EQ(r.chain, (std::vector<fs::path>{mine, bundle_dir() / "system" / "testjet.json",
                                            bundle_dir() / "system" / "testjet-base.json"}));
  ASSERT_TRUE(r.printable) << r.print_error;
  EXPECT_TRUE(r.has_mapping);

  // The README's table, row by row: value and the layer that wins.
  using Row = std::tuple<const char*, const char*, const char*>;
  for (const auto& [key, value, file] : {
           Row{"id", "\"testjet-mine\"", "testjet-mine.json"},
           Row{"name", "\"My TestJet\"", "testjet-mine.json"},
           Row{"vendor", "\"Test Vendor\"", "testjet-base.json"},
           Row{"tray", "\"490 x 390 x 200 mm\"", "testjet-base.json"},
           Row{"layer_thickness", "\"16 um\"", "testjet.json"},
           Row{"clear_coat", "\"0.2 mm\"", "testjet-mine.json"},
           Row{"materials.cyan.name", "\"TestCyan\"", "testjet-base.json"},
           Row{"materials.cyan.label", "[10, 200, 200]", "testjet-mine.json"},
           Row{"materials.cyan.albedo", "[0.07, 0.82, 0.97]", "testjet.json"},
           Row{"materials.cyan.g", "0.5", "testjet-mine.json"},
           Row{"materials.magenta.g", "0.45", "testjet-mine.json"},
           Row{"materials.yellow.g", "0.4", "testjet-base.json"},
           Row{"materials.clear.albedo", "[0, 0, 0]", "testjet-base.json"},
           Row{"mapping.table", "\"testjet.data/cmykw_table.tsv\"", "testjet.json"},
           Row{"calibration.command", "\"written by hand for the profile tests\"", "testjet.json"},
           Row{"calibration.notes", "\"thicker clear coat for outdoor parts\"",
               "testjet-mine.json"},
       }) {
    SCOPED_TRACE(key);
    EXPECT_EQ(shown(r, key), (std::pair<std::string, std::string>{value, file}));
  }
  // "inherits" is the chain, not a value: it is never merged.
  for (const auto& v : r.values) EXPECT_NE(v.key, "inherits");

  // The values as loaded agree.
  const PrinterProfile& p = r.profile;
  EXPECT_EQ(p.id, "testjet-mine");
  EXPECT_NEAR(p.layer_mm, 0.016, 1e-12);
  EXPECT_DOUBLE_EQ(p.clear_coat_mm, 0.2);
  EXPECT_EQ(p.material(MaterialRole::Cyan).label, (std::array<unsigned char, 3>{10, 200, 200}));
  EXPECT_DOUBLE_EQ(p.material(MaterialRole::Magenta).g.z, 0.45);  // scalar replaces the array
  EXPECT_EQ(p.cmykw.size, 2);  // relative to testjet.json's folder

  // Schema order: id first, materials in role order, calibration last.
  ASSERT_FALSE(r.values.empty());
  EXPECT_EQ(r.values.front().key, "id");
  EXPECT_EQ(r.values.back().key.rfind("calibration.", 0), 0u);
  size_t cyan = 0, clear = 0;
  for (size_t i = 0; i < r.values.size(); ++i) {
    if (r.values[i].key == "materials.cyan.name") cyan = i;
    if (r.values[i].key == "materials.clear.name") clear = i;
  }
  EXPECT_LT(cyan, clear);
}

TEST(ProfileBundle, ShowAttributesEveryKeyToItsFile) {
  const ResolvedProfile r =
      resolve_profile(find_profile("testjet-mine", bundle_dirs()), bundle_dirs());
  const std::string text = describe_resolved_profile(r);
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  const auto has_line = [&](const std::string& start, const std::string& end) {
    for (const auto& line : lines)
      if (line.rfind(start, 0) == 0 && line.size() >= end.size() &&
          line.compare(line.size() - end.size(), end.size(), end) == 0)
        return true;
    return false;
  };
  EXPECT_EQ(lines.at(0), "testjet-mine: My TestJet");
  EXPECT_TRUE(
      has_line("  testjet-mine.json ", (bundle_dir() / "user" / "testjet-mine.json").string()))
      << text;
  EXPECT_TRUE(has_line("  testjet-base.json ", "testjet-base.json")) << text;
  EXPECT_TRUE(has_line("printable: yes", "yes")) << text;
  EXPECT_TRUE(has_line("  materials.cyan.label = [10, 200, 200] ", "(testjet-mine.json)")) << text;
  EXPECT_TRUE(has_line("  materials.cyan.albedo = [0.07, 0.82, 0.97] ", "(testjet.json)")) << text;
  EXPECT_TRUE(has_line("  materials.cyan.name = \"TestCyan\" ", "(testjet-base.json)")) << text;
  EXPECT_TRUE(has_line("  layer_thickness = \"16 um\" ", "(testjet.json)")) << text;
  EXPECT_TRUE(has_line("  printer voxel = 0.0423333 x 0.0846667 x 0.016 mm", "um layers)")) << text;
  EXPECT_TRUE(has_line("  solution voxel = 0.0846667 mm", ")")) << text;
  EXPECT_TRUE(
      has_line("  mapping table = " + (bundle_dir() / "system" / "testjet.data" / "cmykw_table.tsv")
                                          .lexically_normal()
                                          .string(),
               "(2^3 nodes, elek2017-eq4, 4 mixture levels)"))
      << text;
  // One value per line: as many value lines as leaves.
  size_t value_lines = 0;
  for (const auto& line : lines)
    if (line.find(" = ") != std::string::npos && line.back() == ')' &&
        line.find("  (") != std::string::npos)
      ++value_lines;
  EXPECT_EQ(value_lines, r.values.size()) << text;
}

TEST(ProfileBundle, FoundThroughTheEnvironment) {
  // The same layers through the real folders: the bundle's system folder on
  // UNSCATTER_PROFILE_PATH, the user layer in $XDG_CONFIG_HOME/unscatter/profiles.
  TempDir dir;
  ScopedEnv xdg("XDG_CONFIG_HOME", dir.path.string());
  ScopedEnv extra("UNSCATTER_PROFILE_PATH", (bundle_dir() / "system").string());
  fs::create_directories(user_profile_dir());
  fs::copy_file(bundle_dir() / "user" / "testjet-mine.json",
                user_profile_dir() / "testjet-mine.json");
  const auto dirs = default_profile_dirs();
  const fs::path mine = find_profile("testjet-mine", dirs);
  EXPECT_EQ(mine, user_profile_dir() / "testjet-mine.json");
  const ResolvedProfile r = resolve_profile(mine, dirs);
  ASSERT_EQ(r.chain.size(), 3u);
  EXPECT_EQ(r.chain[1], bundle_dir() / "system" / "testjet.json");
  EXPECT_TRUE(r.printable) << r.print_error;

  bool listed = false;
  for (const ProfileListing& l : list_profiles(dirs))
    if (l.id == "testjet-mine") listed = l.printable && l.path == mine && l.error.empty();
  EXPECT_TRUE(listed);
}

TEST(ProfileBundle, UserFileShadowingTheVendorFileItInherits) {
  // A user's "testjet.json" that inherits "testjet" shadows the vendor's file by name and
  // still builds on it; show then names files by path, both being testjet.json.
  TempDir dir;
  write_json(dir.path / "testjet.json", json{{"inherits", "testjet"}, {"clear_coat", "0.3 mm"}});
  const std::vector<fs::path> dirs{bundle_dir() / "system", dir.path};
  const fs::path found = find_profile("testjet", dirs);
  EXPECT_EQ(found, dir.path / "testjet.json");
  const ResolvedProfile r = resolve_profile(found, dirs);
  ASSERT_EQ(r.chain.size(), 3u);
  EXPECT_EQ(r.profile.id, "testjet");  // from the vendor's file
  EXPECT_DOUBLE_EQ(r.profile.clear_coat_mm, 0.3);
  const std::string text = describe_resolved_profile(r);
  const auto line_of = [&](const std::string& start) {
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);)
      if (line.rfind(start, 0) == 0) return line;
    return std::string();
  };
  const std::string user_line = line_of("  clear_coat = \"0.3 mm\" ");
  EXPECT_NE(user_line.find("   (" + (dir.path / "testjet.json").string() + ")"), std::string::npos)
      << text;
  const std::string vendor_line = line_of("  layer_thickness = \"16 um\" ");
  EXPECT_NE(vendor_line.find("(" + (bundle_dir() / "system" / "testjet.json").string() + ")"),
            std::string::npos)
      << text;
}

TEST(ProfileBundle, BadFilesGiveOneLineErrorsNamingFileAndKey) {
  const std::vector<fs::path> dirs{bundle_dir() / "system"};
  const fs::path bad = bundle_dir() / "bad";
  expect_error(bad / "cycle-a.json",
               {"cycle-a.json: inherits: cycle cycle-a -> cycle-b -> cycle-a"}, ProfileUse::Base,
               "", dirs);
  expect_error(bad / "unknown-key.json",
               {"unknown-key.json: materials.cyan.sigmat: unknown key", "did you mean 'sigma_t'"},
               ProfileUse::Base, "", dirs);
  expect_error(bad / "label-clash.json",
               {"label-clash.json: materials.white.label: 0 255 255 is also the label of "
                "materials.cyan"},
               ProfileUse::Base, "", dirs);
  expect_error(bad / "label-background.json",
               {"label-background.json: materials.black.label: 0 0 0 is the background"},
               ProfileUse::Base, "", dirs);
  expect_error(bad / "missing-material.json",
               {"missing-material.json: materials.clear: missing", "all six materials"},
               ProfileUse::Base, "", dirs);
  // validate_profile reports the same lines without throwing.
  for (const char* name :
       {"cycle-a", "unknown-key", "label-clash", "label-background", "missing-material"}) {
    SCOPED_TRACE(name);
    const ProfileCheck check = validate_profile(bad / (std::string(name) + ".json"), dirs);
    EXPECT_FALSE(check.ok);
    EXPECT_FALSE(check.message.empty());
    EXPECT_EQ(check.message.find('\n'), std::string::npos);
  }
}

TEST(ProfileValidate, PrintableBaseAndBroken) {
  const std::vector<fs::path> dirs{bundle_dir() / "system"};
  const ProfileCheck printable =
      validate_profile(bundle_dir() / "user" / "testjet-mine.json", dirs);
  EXPECT_TRUE(printable.ok);
  EXPECT_TRUE(printable.printable);
  EXPECT_TRUE(printable.message.empty()) << printable.message;

  // A base is accepted, with what printing would need.
  const ProfileCheck base = validate_profile(bundle_dir() / "system" / "testjet-base.json", dirs);
  EXPECT_TRUE(base.ok) << base.message;
  EXPECT_FALSE(base.printable);
  EXPECT_NE(base.message.find("testjet-base.json: a base profile, not printable: it lacks "
                              "materials.cyan.albedo, materials.magenta.albedo, "
                              "materials.yellow.albedo, materials.black.albedo, "
                              "materials.white.albedo and mapping, which 'unscatter calibrate'"),
            std::string::npos)
      << base.message;
  EXPECT_EQ(base.message.find('\n'), std::string::npos);

  // A profile with a mapping claims to print: a missing table is an error, not a base's gap.
  TempDir dir;
  write_json(dir.path / "stale.json", print_profile());  // its table.tsv is not there
  const ProfileCheck broken = validate_profile(dir.path / "stale.json", {});
  EXPECT_FALSE(broken.ok);
  EXPECT_NE(broken.message.find("stale.json: mapping.table:"), std::string::npos) << broken.message;
  const auto list = list_profiles({dir.path});
  ASSERT_EQ(list.size(), 1u);
  EXPECT_EQ(list[0].id, "printable");
  EXPECT_FALSE(list[0].error.empty());

  const ProfileCheck absent = validate_profile(dir.path / "absent.json", {});
  EXPECT_FALSE(absent.ok);
  EXPECT_NE(absent.message.find("cannot read profile"), std::string::npos) << absent.message;
}

TEST(ProfileShow, ShippedJ750) {
  const fs::path dir = testing::source_dir() / "driver" / "profiles";
  const ResolvedProfile r = resolve_profile(dir / "j750.json", {dir});
  ASSERT_TRUE(r.printable) << r.print_error;
  EXPECT_EQ(r.chain, (std::vector<fs::path>{dir / "j750.json", dir / "polyjet-base.json"}));
  EXPECT_EQ(shown(r, "materials.cyan.label"),
            (std::pair<std::string, std::string>{"[0, 255, 255]", "polyjet-base.json"}));
  EXPECT_EQ(shown(r, "materials.cyan.albedo").second, "j750.json");
  EXPECT_EQ(shown(r, "mapping.mixture_levels"),
            (std::pair<std::string, std::string>{"14", "j750.json"}));
  const std::string text = describe_resolved_profile(r);
  EXPECT_NE(text.find("solution voxel = 0.0846667 mm"), std::string::npos) << text;
  EXPECT_NE(text.find("(33^3 nodes, monte-carlo, 14 mixture levels)"), std::string::npos) << text;

  // A base shows too, saying why it cannot print.
  const ResolvedProfile base = resolve_profile(dir / "polyjet-base.json", {dir});
  EXPECT_FALSE(base.printable);
  const std::string base_text = describe_resolved_profile(base);
  EXPECT_EQ(base.missing_for_print,
            (std::vector<std::string>{"materials.cyan.albedo", "materials.magenta.albedo",
                                      "materials.yellow.albedo", "materials.black.albedo",
                                      "materials.white.albedo", "mapping"}));
  EXPECT_TRUE(r.missing_for_print.empty());
  EXPECT_NE(base_text.find("printable: no, a base profile to inherit or calibrate: it lacks "
                           "materials.cyan.albedo, "),
            std::string::npos)
      << base_text;
}

TEST(PrinterProfile, RoleNames) {
  EXPECT_STREQ(role_name(MaterialRole::Cyan), "cyan");
  EXPECT_STREQ(role_name(MaterialRole::Clear), "clear");
  PrinterProfile empty;
  EXPECT_THROW(empty.material(MaterialRole::Black), ProfileError);
}

}  // namespace
}  // namespace unscatter
