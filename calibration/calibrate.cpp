#include "calibration/calibrate.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <ostream>
#include <regex>
#include <sstream>
#include <string_view>

#include <nlohmann/json.hpp>

#include "calibration/calibration_chart.h"
#include "calibration/reflectance_mc.h"
#include "core/color/color.h"
#include "core/common/error.h"
#include "core/gamut/printer_gamut.h"
#include "formats/atomic_output.h"
#include "formats/cmykw_table_io.h"
#include "formats/comment_lines.h"
#include "formats/gamut_io.h"
#include "formats/halftone_coverage_io.h"
#include "formats/json_text.h"
#include "formats/measured_patches_io.h"
#include "formats/profile_json.h"
#include "formats/text_fields.h"

namespace unscatter {

namespace {

namespace fs = std::filesystem;

// DESIGN section 3: linear display values are clamped here before inverting R, so that a
// channel a material does not reflect at all (cyan's red) still gets a finite albedo.
constexpr double kMinDisplayLinear = 0.001;

// Quotes a command-line word for a POSIX shell when it needs quoting.
std::string shell_word(const std::string& word) {
  const bool plain = !word.empty() && std::all_of(word.begin(), word.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) ||
           std::string_view("-_./=:+,").find(c) != std::string_view::npos;
  });
  if (plain) return word;
  std::string quoted = "'";
  for (char c : word) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

// Every patch the calibration predicted: the fit's single-ink patches, then the check.
void write_halftone_patches_tsv(const CalibrationResult& result, const fs::path& path,
                                const std::string& comment) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw OutputError(path.string() + ": cannot write the patch file");
  write_comment_lines(out, comment);
  out << "# linear RGB of thick halftoned patches predicted by the whole-print engine (voxels, "
         "with standard error), of the same block of the homogeneous material the tonal model "
         "says the mixture is (homogeneous), and the model's semi-infinite colour; set fit: "
         "single-ink patches the coverage was fitted to, dE00 against the slab-referred "
         "voxels; set check: the finished table on the ColorChecker, dE00 voxels against "
         "homogeneous\n";
  out << "set\tname\tc\tm\ty\tk\tw\tvoxels_r\tvoxels_g\tvoxels_b\tse_r\tse_g\tse_b\t"
         "homogeneous_r\thomogeneous_g\thomogeneous_b\tmodel_r\tmodel_g\tmodel_b\tde00\n";
  auto rows = [&](const char* set, const std::vector<HalftonePatch>& patches) {
    for (const HalftonePatch& p : patches) {
      char text[512];
      std::snprintf(text, sizeof text,
                    "%s\t%s\t%.6g\t%.6g\t%.6g\t%.6g\t%.6g\t%.6f\t%.6f\t%.6f\t%.6f\t%.6f\t%.6f\t"
                    "%.6f\t%.6f\t%.6f\t%.6f\t%.6f\t%.6f\t%.3f\n",
                    set, p.name.c_str(), double(p.mixture[0]), double(p.mixture[1]),
                    double(p.mixture[2]), double(p.mixture[3]), double(p.mixture[4]), p.voxels.x,
                    p.voxels.y, p.voxels.z, p.voxels_se.x, p.voxels_se.y, p.voxels_se.z,
                    p.homogeneous.x, p.homogeneous.y, p.homogeneous.z, p.model.x, p.model.y,
                    p.model.z, p.delta_e00);
      out << text;
    }
  };
  rows("fit", result.halftone_fit.patches);
  rows("check", result.halftone_check);
  out.flush();
  if (!out) throw OutputError(path.string() + ": write failed");
}

std::string rebuilt_command(const CalibrateOptions& o) {
  std::string command = "unscatter calibrate --base " + shell_word(o.base);
  // Without --out the destination depends on the user's environment; recording the path
  // actually written would make the command mean something else when rerun.
  if (!o.out.empty()) command += " --out " + shell_word(o.out.generic_string());
  command += " --table-size " + std::to_string(o.table_size) + " --mixture-levels " +
             std::to_string(o.mixture_levels);
  if (o.reflectance_model != ReflectanceModel::ElekEq4)
    command += std::string(" --reflectance ") + reflectance_model_name(o.reflectance_model);
  if (o.reflectance_model == ReflectanceModel::MonteCarlo && o.monte_carlo_curve.empty() &&
      o.curve_spp != CalibrateOptions{}.curve_spp)
    command += " --curve-spp " + std::to_string(o.curve_spp);
  if (!o.patches.empty()) command += " --patches " + shell_word(o.patches.generic_string());
  if (o.tonal_model != TonalModel::Linear) {
    command += std::string(" --tonal-model ") + tonal_model_name(o.tonal_model);
    if (o.halftone.block.spp != HalftoneFitOptions{}.block.spp)
      command += " --patch-spp " + std::to_string(o.halftone.block.spp);
  }
  if (!o.measured.empty()) {
    command += " --measured " + shell_word(o.measured.generic_string());
    if (!o.chart.empty()) command += " --chart " + shell_word(o.chart.generic_string());
    if (o.material_fit.block.spp != MaterialFitOptions{}.block.spp)
      command += " --fit-spp " + std::to_string(o.material_fit.block.spp);
    if (o.material_fit.sweeps != MaterialFitOptions{}.sweeps)
      command += " --fit-sweeps " + std::to_string(o.material_fit.sweeps);
  }
  if (o.seed != 0) command += " --seed " + std::to_string(o.seed);
  if (!o.id.empty()) command += " --id " + shell_word(o.id);
  if (!o.name.empty()) command += " --name " + shell_word(o.name);
  return command;
}

// A profile id from a file stem: lower case, anything outside [a-z0-9._-] becomes '-'.
std::string id_from_stem(const std::string& stem) {
  std::string id = lower(stem);
  for (char& c : id)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-')) c = '-';
  return id.empty() ? std::string("calibrated") : id;
}

bool valid_id(const std::string& id) {
  return !id.empty() && std::all_of(id.begin(), id.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '.' || c == '_' || c == '-';
  });
}

bool same_file(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  return fs::equivalent(a, b, ec) && !ec;
}

// What to write as "inherits" so that the loader, which looks for "<inherits>.json" beside the
// child and then in the profile folders, finds exactly `base`: its bare name when that lookup
// lands on it (the shipped case), else its path relative to the child's folder.
std::string inherits_value(const fs::path& base, const fs::path& out,
                           const std::vector<fs::path>& dirs) {
  const std::string name = base.stem().string();
  std::vector<fs::path> candidates{out.parent_path() / (name + ".json")};
  for (auto it = dirs.rbegin(); it != dirs.rend(); ++it)
    candidates.push_back(*it / (name + ".json"));
  for (const fs::path& c : candidates) {
    std::error_code ec;
    if (!fs::is_regular_file(c, ec)) continue;
    if (same_file(c, base)) return name;
    break;
  }
  const fs::path base_abs = fs::absolute(base);
  const fs::path out_dir = fs::absolute(out).parent_path();
  fs::path relative = base_abs.lexically_relative(out_dir);
  const fs::path target = relative.empty() ? base_abs : relative;
  return (target.parent_path() / target.stem()).generic_string();
}

// nlohmann prints one array element per line; number triples read better on one line, as in
// the hand-written base profiles.
std::string compact_number_arrays(const std::string& text) {
  static const std::regex number_array(
      R"(\[\s*(-?[0-9][0-9.eE+-]*(\s*,\s*-?[0-9][0-9.eE+-]*)*)\s*\])");
  std::string out;
  size_t last = 0;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), number_array);
       it != std::sregex_iterator(); ++it) {
    const std::smatch& m = *it;
    out.append(text, last, static_cast<size_t>(m.position()) - last);
    std::string joined;
    std::istringstream parts(m[1].str());
    for (std::string part; std::getline(parts, part, ',');) {
      if (!joined.empty()) joined += ", ";
      const size_t first = part.find_first_not_of(" \t\r\n");
      const size_t final = part.find_last_not_of(" \t\r\n");
      joined += part.substr(first, final - first + 1);
    }
    out += "[" + joined + "]";
    last = static_cast<size_t>(m.position() + m.length());
  }
  out.append(text, last, std::string::npos);
  return out;
}

// What a material fit was started on, to refuse resuming another: everything its walks
// depend on (the base's optics and printer grid, each patch's voxels and measurement, the
// blocks, the fit's settings). Names pass through JSON's UTF-8 with bad bytes replaced, so the
// object compares equal to what settings.json reads back.
nlohmann::json material_fit_settings_json(const PrinterProfile& profile,
                                          const std::vector<ChartMeasurement>& measured,
                                          const MaterialFitOptions& o) {
  auto vec = [](const glm::dvec3& v) { return nlohmann::json::array({v.x, v.y, v.z}); };
  nlohmann::json materials = nlohmann::json::array();
  for (const Material& m : profile.materials)
    materials.push_back({{"name", m.name},
                         {"role", role_name(m.role)},
                         {"sigma_t", vec(m.sigma_t)},
                         {"albedo", vec(m.albedo)},
                         {"g", vec(m.g)}});
  nlohmann::json patches = nlohmann::json::array();
  for (const ChartMeasurement& m : measured) {
    const CalibrationPatch& p = m.patch;
    patches.push_back({{"id", p.id},
                       {"name", p.name},
                       {"layer", p.layer},
                       {"mixture", p.mixture},
                       {"layer_material", role_name(p.layer_material)},
                       {"layer_mm", p.layer_mm},
                       {"base", role_name(p.base)},
                       {"measured", vec(m.linear_rgb)}});
  }
  const nlohmann::json settings = {{"base",
                                    {{"id", profile.id},
                                     {"dpi_x", profile.dpi_x},
                                     {"dpi_y", profile.dpi_y},
                                     {"layer_mm", profile.layer_mm},
                                     {"clear_coat_mm", profile.clear_coat_mm},
                                     {"index_of_refraction", profile.index_of_refraction},
                                     {"materials", materials}}},
                                   {"patches", patches},
                                   {"blocks",
                                    {{"width_mm", o.block.width_mm},
                                     {"thickness_mm", o.block.thickness_mm},
                                     {"liner_mm", o.block.liner_mm},
                                     {"sensor_mm", o.block.sensor_mm},
                                     {"spp", o.block.spp},
                                     {"seed", o.block.seed}}},
                                   {"fit",
                                    {{"sweeps", o.sweeps},
                                     {"log_step", o.log_step},
                                     {"max_log_change", o.max_log_change},
                                     {"measurement_de00", o.measurement_de00},
                                     {"prior_log_sd", o.prior_log_sd}}}};
  return nlohmann::json::parse(json_text(settings));
}

// For --resume: whether `dir` holds a fit started on `settings`. Throws InputError naming what
// differs (so that the user knows which option to give back) or why settings.json does not
// read.
void check_material_fit_checkpoint(const fs::path& dir, const nlohmann::json& settings) {
  const fs::path file = dir / "settings.json";
  if (!fs::exists(file))
    throw InputError("--resume: no unfinished material fit at " + dir.string() +
                     " (run without --resume)");
  nlohmann::json before;
  try {
    std::ifstream in(file);
    before = nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    throw InputError(file.string() + ": " + e.what() + " (run without --resume to start over)");
  }
  const std::pair<const char*, const char*> parts[] = {
      {"base", "another base profile (its materials, resolution or coat)"},
      {"patches", "another measurement or chart"},
      {"blocks", "other patch blocks (--fit-spp, --seed or the chart's patch size)"},
      {"fit", "other fit settings (--fit-sweeps)"}};
  std::string differs;
  for (const auto& [key, what] : parts)
    if (!before.contains(key) || before[key] != settings[key])
      differs += std::string(differs.empty() ? "" : "; ") + what;
  if (!differs.empty())
    throw InputError("--resume: the material fit in " + dir.string() + " was started on " +
                     differs +
                     ": run the command it was started with, or run without --resume "
                     "to start over");
}

}  // namespace

fs::path material_fit_checkpoint_dir(const fs::path& profile_path) {
  return profile_path.parent_path() / (profile_path.stem().string() + ".fit.partial");
}

void write_profile_document(const fs::path& path, const nlohmann::ordered_json& doc) {
  const std::string text = compact_number_arrays(json_text(doc, 2)) + "\n";
  write_atomically(path, [&](const fs::path& temporary) {
    std::ofstream out(temporary, std::ios::binary);
    out << text;
    out.flush();
    if (!out) throw OutputError(temporary.string() + ": write failed");
  });
}

const char* reflectance_model_name(ReflectanceModel model) {
  return model == ReflectanceModel::MonteCarlo ? "monte-carlo" : "elek2017-eq4";
}

ReflectanceModel parse_reflectance_model(const std::string& name) {
  if (name == "elek2017-eq4") return ReflectanceModel::ElekEq4;
  if (name == "monte-carlo") return ReflectanceModel::MonteCarlo;
  throw Error("reflectance model '" + name + "' is not one of 'elek2017-eq4', 'monte-carlo'");
}

const char* tonal_model_name(TonalModel model) {
  return model == TonalModel::Halftone ? "halftone" : "linear";
}

TonalModel parse_tonal_model(const std::string& name) {
  if (name == "linear") return TonalModel::Linear;
  if (name == "halftone") return TonalModel::Halftone;
  throw Error("unknown tonal model '" + name + "' (expected linear or halftone)");
}

ReflectanceCurve calibration_curve(const CalibrateOptions& options) {
  if (options.reflectance_model == ReflectanceModel::ElekEq4) return ReflectanceCurve::eq4();
  if (options.monte_carlo_curve.empty())
    throw Error(
        "reflectance model 'monte-carlo' needs the tabulated R_mc curve (calibrate traces it)");
  return ReflectanceCurve::from_table(options.monte_carlo_curve);
}

glm::dvec3 albedo_from_display(const ReflectanceCurve& curve, const std::array<int, 3>& srgb8) {
  glm::dvec3 linear = srgb8_to_linear(srgb8[0], srgb8[1], srgb8[2]);
  for (int c = 0; c < 3; ++c) linear[c] = std::max(linear[c], kMinDisplayLinear);
  return curve.inverse(linear);
}

std::map<MaterialRole, std::array<int, 3>> read_patch_colors(const fs::path& csv,
                                                             const PrinterProfile& profile) {
  std::ifstream in(csv, std::ios::binary);
  if (!in) throw InputError(csv.string() + ": cannot open the patch colour file");
  std::map<MaterialRole, std::array<int, 3>> colors;
  std::string line;
  int line_number = 0;
  bool seen_data = false;
  const auto fail = [&](const std::string& what) {
    throw InputError(csv.string() + ":" + std::to_string(line_number) + ": " + what);
  };
  while (std::getline(in, line)) {
    ++line_number;
    const std::string_view text = trim(line);
    if (text.empty() || text.front() == '#') continue;
    std::vector<std::string_view> fields;
    for (std::string_view rest = text;;) {
      const size_t comma = rest.find(',');
      fields.push_back(trim(rest.substr(0, comma)));
      if (comma == std::string_view::npos) break;
      rest.remove_prefix(comma + 1);
    }
    int probe = 0;
    // A first line whose R is not a number is a header such as "material,R,G,B".
    if (!seen_data && fields.size() >= 2 && !parse_int(fields[1], probe)) {
      seen_data = true;
      continue;
    }
    seen_data = true;
    if (fields.size() != 4)
      fail("expected 4 fields \"material,R,G,B\", found " + std::to_string(fields.size()));
    const std::string key = lower(fields[0]);
    const Material* found = nullptr;
    for (const Material& m : profile.materials)
      if (key == role_name(m.role) || key == lower(m.name)) found = &m;
    if (!found) {
      std::string known;
      for (MaterialRole role : kMixingRoles)
        known += (known.empty() ? "" : ", ") + std::string(role_name(role)) + " (" +
                 profile.material(role).name + ")";
      fail("unknown material '" + std::string(fields[0]) + "' (known: " + known + ")");
    }
    if (found->role == MaterialRole::Clear)
      fail("the clear material is not calibrated from a patch: it does not scatter");
    std::array<int, 3> rgb{};
    for (size_t c = 0; c < 3; ++c)
      if (!parse_int(fields[c + 1], rgb[c]) || rgb[c] < 0 || rgb[c] > 255)
        fail(std::string("channel ") + "RGB"[c] + ": '" + std::string(fields[c + 1]) +
             "' is not an integer in 0..255");
    if (!colors.emplace(found->role, rgb).second)
      fail(std::string("a second patch for ") + role_name(found->role));
  }
  return colors;
}

CalibrationResult calibrate(const CalibrateOptions& options, Interrupter& interrupter,
                            std::ostream* log) {
  if (options.resume && options.measured.empty())
    throw InputError("--resume: only a material fit (--measured) keeps a checkpoint");
  // Checked before any work: the id becomes a file name, and the reload at the end would reject
  // it only after the files were written.
  if (!options.id.empty() && !valid_id(options.id))
    throw Error("calibrate: '" + options.id +
                "' is not a valid profile id (use lower-case letters, digits, '.', '_' and '-')");
  if (options.table_size < 2 || options.table_size > 256)
    throw Error("calibrate: table size " + std::to_string(options.table_size) +
                " is not in [2, 256]");
  if (options.mixture_levels < 2 || options.mixture_levels > 40)
    throw Error("calibrate: mixture levels " + std::to_string(options.mixture_levels) +
                " is not in [2, 40]");
  const std::vector<fs::path> dirs =
      options.profile_dirs.empty() ? default_profile_dirs() : options.profile_dirs;
  const fs::path base_path = find_profile(options.base, dirs);
  PrinterProfile profile = load_profile(base_path, dirs, ProfileUse::Base);
  if (log) *log << "base profile " << profile.id << " (" << base_path.string() << ")\n";

  // Where the child goes: the user's --out as given, else the user's profile folder, where
  // `unscatter print --profile <id>` finds it. Vendor folders are read-only, so an implicit
  // destination that turns out to be one (XDG_CONFIG_HOME pointing into /usr/share) is refused.
  std::string id = options.id;
  fs::path out_path = options.out;
  if (out_path.empty()) {
    if (id.empty()) id = profile.id + "-calibrated";
    const fs::path user_dir = user_profile_dir();
    if (user_dir.empty())
      throw OutputError(
          "calibrate: no user profile folder (neither XDG_CONFIG_HOME nor HOME is set); give "
          "the profile to write with --out");
    for (const fs::path& vendor : vendor_profile_dirs())
      if (vendor == user_dir || same_file(vendor, user_dir))
        throw OutputError(user_dir.string() +
                          ": the user profile folder is a read-only vendor profile folder; give "
                          "the profile to write with --out");
    out_path = user_dir / (id + ".json");
  } else if (id.empty()) {
    id = id_from_stem(out_path.stem().string());
  }
  if (same_file(base_path, out_path))
    throw OutputError(out_path.string() +
                      ": is the base profile itself; a calibration writes a new profile that "
                      "inherits it");

  // R_mc, traced with the base's optics unless given: one g and index for every material. A
  // base calibrated with a traced curve hands it down (it depends on g and the index alone).
  MonteCarloCurve traced;
  CalibrateOptions with_curve = options;
  if (options.reflectance_model == ReflectanceModel::MonteCarlo &&
      options.monte_carlo_curve.empty() && !options.measured.empty() &&
      !profile.reflectance_curve.empty())
    with_curve.monte_carlo_curve = profile.reflectance_curve;
  if (options.reflectance_model == ReflectanceModel::MonteCarlo &&
      with_curve.monte_carlo_curve.empty()) {
    MonteCarloCurveOptions curve_options;
    curve_options.g = profile.material(MaterialRole::White).g.x;
    for (MaterialRole role : kMixingRoles)
      for (int c = 0; c < 3; ++c)
        if (profile.material(role).g[c] != curve_options.g)
          throw Error(
              "calibrate: the Monte Carlo curve is traced for one Henyey-Greenstein g, "
              "but " +
              std::string(role_name(role)) + " has g " +
              std::to_string(profile.material(role).g[c]) + " and white " +
              std::to_string(curve_options.g));
    curve_options.index_of_refraction = profile.index_of_refraction;
    curve_options.spp = options.curve_spp;
    curve_options.seed = options.seed;
    traced = monte_carlo_reflectance_curve(curve_options, interrupter);
    with_curve.monte_carlo_curve = traced.table();
    if (log) {
      char line[200];
      std::snprintf(line, sizeof line,
                    "R_mc: %zu albedos, semi-infinite slab, g %.3g, n %.3g, %llu paths each, "
                    "%.1f s\n",
                    traced.albedo.size(), curve_options.g, curve_options.index_of_refraction,
                    static_cast<unsigned long long>(traced.spp), traced.seconds);
      *log << line;
    }
  }
  const ReflectanceCurve curve = calibration_curve(with_curve);
  const auto patches = options.patches.empty() ? std::map<MaterialRole, std::array<int, 3>>{}
                                               : read_patch_colors(options.patches, profile);

  CalibrationResult result;
  fs::path checkpoint_dir;  // the material fit's, when there is one
  if (!options.measured.empty()) {
    // The chart as it was printed: its patch list, or the one the base makes.
    const std::string chart_source =
        options.chart.empty() ? "the chart calibration-chart --profile " + profile.id + " makes"
                              : options.chart.string();
    CalibrationChartOptions chart_options;
    const std::vector<CalibrationPatch> chart =
        options.chart.empty()
            ? make_calibration_chart(profile).patches
            : read_calibration_chart_csv(options.chart, profile, &chart_options.patch_mm);
    const std::vector<ChartMeasurement> measured = match_chart_measurements(
        chart, read_measured_patches(options.measured), options.measured.string(), chart_source);
    MaterialFitOptions fit_options = options.material_fit;
    // The blocks are the chart's patches as printed (a chart of other patch sizes than the
    // default says so in its patch list).
    const PatchPredictionOptions chart_block = chart_patch_block(chart_options);
    fit_options.block.width_mm = chart_block.width_mm;
    fit_options.block.sensor_mm = chart_block.sensor_mm;
    fit_options.block.seed = options.seed;
    // After every material step the fit's state goes to <stem>.fit.partial/ beside the
    // profile (minutes of work at the chart's size), so a killed fit continues with --resume;
    // the folder also holds what the fit was started on, and goes once the profile is written.
    checkpoint_dir = material_fit_checkpoint_dir(out_path);
    const nlohmann::json started_on = material_fit_settings_json(profile, measured, fit_options);
    if (options.resume) {
      check_material_fit_checkpoint(checkpoint_dir, started_on);
      const fs::path state_file = checkpoint_dir / "state.json";
      // No state yet: killed before its first material step; the fit starts over.
      if (fs::exists(state_file)) {
        try {
          std::ifstream in(state_file);
          fit_options.resume =
              material_fit_state_from_json(nlohmann::json::parse(in), state_file.string());
        } catch (const std::exception& e) {
          throw InputError(state_file.string() + ": " + e.what() +
                           " (run without --resume to start over)");
        }
      }
    } else {
      if (fs::exists(checkpoint_dir) && log)
        *log << "removing the unfinished material fit " << checkpoint_dir.string()
             << " (use --resume to continue it)\n";
      try {
        fs::remove_all(checkpoint_dir);
        fs::create_directories(checkpoint_dir);
      } catch (const fs::filesystem_error& e) {
        throw OutputError(checkpoint_dir.string() + ": " + e.code().message());
      }
      write_file_atomically(checkpoint_dir / "settings.json", json_text(started_on, 2) + "\n");
    }
    fit_options.on_step = [&](const MaterialFitState& state) {
      write_file_atomically(checkpoint_dir / "state.json",
                            json_text(material_fit_state_json(state)) + "\n");
    };
    if (log)
      *log << "material fit: " << measured.size() << " measured patches of " << chart_source << ", "
           << fit_options.block.spp << " paths per sample, " << fit_options.sweeps << " sweeps\n";
    if (log && fit_options.resume)
      *log << "material fit: resumed after "
           << fit_options.resume->sweeps_done * kFittedMaterials + fit_options.resume->steps_done
           << " of " << fit_options.sweeps * kFittedMaterials << " material steps\n";
    try {
      result.material_fit = fit_materials(profile, measured, fit_options, interrupter, log);
    } catch (const CancelledError&) {
      throw CancelledError("cancelled during the material fit; " + checkpoint_dir.string() +
                           " keeps its state: the same command with --resume continues it");
    }
    profile.materials = result.material_fit.materials;
    if (log) {
      const MaterialFit& fit = result.material_fit;
      const MaterialFitSummary summary = summarize_material_fit(fit);
      char line[200];
      std::snprintf(line, sizeof line,
                    "materials fitted in %.0f s: chart dE00 mean %.2f -> %.2f, max %.2f\n",
                    fit.seconds, summary.mean_before, summary.mean_after, summary.max_after);
      *log << line;
      for (const MaterialFitPatch& p : fit.patches) {
        std::snprintf(line, sizeof line, "  patch %3d %-32s dE00 %5.2f -> %5.2f%s\n", p.id,
                      p.name.c_str(), p.de00_before, p.de00_after, p.fitted ? "  (fitted)" : "");
        *log << line;
      }
      for (MaterialRole role : kMixingRoles) {
        const Material& m = profile.material(role);
        const MaterialUncertainty& u = fit.uncertainty[size_t(role)];
        std::snprintf(line, sizeof line,
                      "  %-8s sigma_t %.3f %.3f %.3f 1/mm (sd %.0f %.0f %.0f %%)  albedo "
                      "%.6f %.6f %.6f\n",
                      role_name(role), m.sigma_t.x, m.sigma_t.y, m.sigma_t.z, 100 * u.sigma_t.x,
                      100 * u.sigma_t.y, 100 * u.sigma_t.z, m.albedo.x, m.albedo.y, m.albedo.z);
        *log << line;
      }
    }
  }
  for (size_t i = 0; i < kMixingRoles.size(); ++i) {
    Material& m = profile.materials[static_cast<size_t>(profile.material_index(kMixingRoles[i]))];
    if (auto it = patches.find(m.role); it != patches.end()) m.display_srgb = it->second;
    if (options.measured.empty()) m.albedo = albedo_from_display(curve, m.display_srgb);
    result.sigma_t[i] = m.sigma_t;
    result.display_srgb[i] = m.display_srgb;
    result.albedo[i] = m.albedo;
    if (log && options.measured.empty()) {
      char line[160];
      std::snprintf(line, sizeof line, "  %-8s %-16s display %3d %3d %3d  albedo %.6f %.6f %.6f\n",
                    role_name(m.role), m.name.c_str(), m.display_srgb[0], m.display_srgb[1],
                    m.display_srgb[2], m.albedo.x, m.albedo.y, m.albedo.z);
      *log << line;
    }
  }

  if (options.tonal_model == TonalModel::Halftone) {
    HalftoneFitOptions fit_options = options.halftone;
    fit_options.block.seed = options.seed;
    if (log && options.coverage.empty())
      *log << "halftone patches: " << 4 * fit_options.knots.size()
           << " single-ink patches, halftoned and predicted (" << fit_options.block.spp
           << " paths per sample)\n";
    if (options.coverage.empty())
      result.halftone_fit = fit_halftone_coverage(profile, curve, fit_options, interrupter, log);
    else
      result.halftone_fit.coverage = options.coverage;
    profile.coverage = result.halftone_fit.coverage;
    if (log && options.coverage.empty()) {
      const DeltaESummary fit = summarize_delta_e(result.halftone_fit.patches);
      char line[200];
      std::snprintf(line, sizeof line,
                    "halftone coverage fitted in %.0f s: residual dE00 mean %.2f, max %.2f (%s)\n",
                    result.halftone_fit.seconds, fit.mean, fit.max, fit.worst.c_str());
      *log << line;
    }
  }

  const auto start = std::chrono::steady_clock::now();
  result.table =
      build_cmykw_table(profile, curve, options.mixture_levels, options.table_size, interrupter);
  result.table_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (log) {
    char line[160];
    std::snprintf(line, sizeof line,
                  "RGB -> CMYKW table: %d^3 nodes from %zu mixtures (%d levels), %s, %.1f s\n",
                  options.table_size, cmykw_mixture_grid(options.mixture_levels).size(),
                  options.mixture_levels, reflectance_model_name(options.reflectance_model),
                  result.table_seconds);
    *log << line;
  }

  // The gamut the job maps targets into, from the same mixtures and curve as the table.
  result.gamut = PrinterGamut::from_profile(profile, curve).boundary();
  if (log) {
    char line[160];
    std::snprintf(line, sizeof line, "printer gamut: L* %.2f to %.2f, %d hue sectors\n",
                  result.gamut.min_lightness, result.gamut.max_lightness, result.gamut.hue_sectors);
    *log << line;
  }

  // The finished table's promise, checked on the ColorChecker as printed.
  if (options.tonal_model == TonalModel::Halftone && options.check_colorchecker) {
    PrinterProfile checked = profile;
    checked.cmykw = as_written(result.table);  // near white, the file's rounding shows
    HalftoneFitOptions check_options = options.halftone;
    check_options.block.seed = options.seed;
    const PatchPredictor predictor(checked, check_options.block, interrupter);
    std::vector<std::string> names;
    const std::vector<glm::dvec3> targets = colorchecker_targets(&names);
    if (log) *log << "checking the table on the ColorChecker, halftoned and predicted:\n";
    result.halftone_check =
        check_tonal_model(checked, curve, predictor, targets, names, 1000, interrupter, log);
    if (log) {
      const DeltaESummary check = summarize_delta_e(result.halftone_check);
      char line[200];
      std::snprintf(line, sizeof line,
                    "ColorChecker, halftoned patches against the table's promise: dE00 mean "
                    "%.2f, max %.2f (%s)\n",
                    check.mean, check.max, check.worst.c_str());
      *log << line;
    }
  }

  // Files: PROFILE.json and PROFILE.data/cmykw_table.tsv beside it.
  const fs::path out_dir = out_path.parent_path();
  const std::string stem = out_path.stem().string();
  const std::string table_relative = stem + ".data/cmykw_table.tsv";
  result.profile_path = out_path;
  result.table_path = out_dir / (stem + ".data") / "cmykw_table.tsv";
  const std::string command = options.command.empty() ? rebuilt_command(options) : options.command;
  try {
    fs::create_directories(result.table_path.parent_path());
  } catch (const fs::filesystem_error& e) {
    throw OutputError(result.table_path.parent_path().string() + ": " + e.code().message());
  }

  const std::string comment = "RGB -> CMYKW table of profile " + id + "\n" + command;
  write_atomically(result.table_path,
                   [&](const fs::path& path) { write_cmykw_table(result.table, path, comment); });
  const std::string gamut_relative = stem + ".data/gamut.tsv";
  result.gamut_path = out_dir / gamut_relative;
  write_atomically(result.gamut_path, [&](const fs::path& path) {
    write_gamut_tsv(result.gamut, path, "printer gamut of profile " + id + "\n" + command);
  });
  const std::string coverage_relative = stem + ".data/halftone_coverage.tsv";
  const std::string patches_relative = stem + ".data/halftone_patches.tsv";
  if (options.tonal_model == TonalModel::Halftone) {
    result.coverage_path = out_dir / coverage_relative;
    write_atomically(result.coverage_path, [&](const fs::path& path) {
      write_halftone_coverage_tsv(result.halftone_fit.coverage, path,
                                  "halftone coverage of profile " + id + "\n" + command);
    });
    result.halftone_patches_path = out_dir / patches_relative;
    write_atomically(result.halftone_patches_path, [&](const fs::path& path) {
      write_halftone_patches_tsv(result, path,
                                 "halftoned patches of profile " + id + "\n" + command);
    });
  }
  const std::string fit_relative = stem + ".data/material_fit.tsv";
  if (!options.measured.empty()) {
    result.material_fit_path = out_dir / fit_relative;
    write_atomically(result.material_fit_path, [&](const fs::path& path) {
      write_material_fit_tsv(result.material_fit, path,
                             "material fit of profile " + id + "\n" + command);
    });
  }
  const std::string curve_relative = stem + ".data/reflectance_mc.tsv";
  if (!traced.albedo.empty()) {
    result.curve_path = out_dir / curve_relative;
    const std::string curve_comment =
        "R_mc(albedo) of profile " + id +
        ": semi-infinite slab, light from all around, sensor at normal incidence\n" + command;
    write_atomically(result.curve_path, [&](const fs::path& path) {
      write_monte_carlo_curve(traced, path, curve_comment);
    });
  }

  nlohmann::ordered_json doc;
  doc["id"] = id;
  doc["name"] = options.name.empty() ? profile.name + " (calibrated)" : options.name;
  doc["inherits"] = inherits_value(base_path, out_path, dirs);
  nlohmann::ordered_json materials = nlohmann::ordered_json::object();
  for (size_t i = 0; i < kMixingRoles.size(); ++i) {
    nlohmann::ordered_json m;
    // Measured colours are part of what this profile was calibrated from: keep them in it.
    if (patches.count(kMixingRoles[i]))
      m["display_srgb"] = {result.display_srgb[i][0], result.display_srgb[i][1],
                           result.display_srgb[i][2]};
    m["albedo"] = {result.albedo[i].x, result.albedo[i].y, result.albedo[i].z};
    if (!options.measured.empty()) {
      char text[96];
      std::snprintf(text, sizeof text, "%.9g %.9g %.9g 1/mm", result.sigma_t[i].x,
                    result.sigma_t[i].y, result.sigma_t[i].z);
      m["sigma_t"] = text;
    }
    materials[role_name(kMixingRoles[i])] = m;
  }
  doc["materials"] = materials;
  doc["mapping"] = {{"reflectance_model", reflectance_model_name(options.reflectance_model)},
                    {"mixture_levels", options.mixture_levels},
                    {"table", table_relative}};
  doc["calibration"] = {{"command", command},
                        {"seed", options.seed},
                        {"display_colors", options.patches.empty()
                                               ? std::string("DESIGN section 3")
                                               : "patches " + options.patches.filename().string()},
                        {"table_size", options.table_size},
                        {"gamut", gamut_relative}};
  if (!traced.albedo.empty()) {
    doc["calibration"]["reflectance_curve"] = curve_relative;
    doc["calibration"]["curve_spp"] = traced.spp;
  }
  if (options.tonal_model == TonalModel::Halftone) {
    const HalftoneFitOptions& h = options.halftone;
    const DeltaESummary fit = summarize_delta_e(result.halftone_fit.patches);
    const DeltaESummary check = summarize_delta_e(result.halftone_check);
    nlohmann::ordered_json& c = doc["calibration"];
    c["tonal_model"] = tonal_model_name(options.tonal_model);
    c["halftone_coverage"] = coverage_relative;
    c["halftone_patches"] = patches_relative;
    c["patch_block_mm"] = {h.block.width_mm, h.block.width_mm, h.block.thickness_mm};
    c["patch_liner_mm"] = h.block.liner_mm;
    c["patch_sensor_mm"] = h.block.sensor_mm;
    c["patch_spp"] = h.block.spp;
    nlohmann::ordered_json residual = nlohmann::ordered_json::object();
    if (!result.halftone_fit.patches.empty()) {
      residual["fit_mean"] = fit.mean;
      residual["fit_max"] = fit.max;
    }
    if (!result.halftone_check.empty()) {
      residual["colorchecker_mean"] = check.mean;
      residual["colorchecker_max"] = check.max;
    }
    c["residual_de00"] = residual;
  }
  if (!options.measured.empty()) {
    const MaterialFit& fit = result.material_fit;
    nlohmann::ordered_json& c = doc["calibration"];
    c["display_colors"] = "fitted to measured chart " + options.measured.filename().string();
    c["measured"] = options.measured.filename().string();
    c["material_fit"] = fit_relative;
    const PatchPredictionOptions& block = fit.block;
    c["fit_block_mm"] = {block.width_mm, block.width_mm, block.thickness_mm};
    c["fit_sensor_mm"] = block.sensor_mm;
    c["fit_spp"] = block.spp;
    c["fit_sweeps"] = options.material_fit.sweeps;
    const MaterialFitSummary summary = summarize_material_fit(fit);
    if (!c.contains("residual_de00")) c["residual_de00"] = nlohmann::ordered_json::object();
    c["residual_de00"]["measured_before_mean"] = summary.mean_before;
    c["residual_de00"]["measured_mean"] = summary.mean_after;
    c["residual_de00"]["measured_max"] = summary.max_after;
    nlohmann::ordered_json sd = nlohmann::ordered_json::object();
    for (MaterialRole role : kMixingRoles) {
      const MaterialUncertainty& u = fit.uncertainty[size_t(role)];
      sd[role_name(role)] = {{"sigma_t", {u.sigma_t.x, u.sigma_t.y, u.sigma_t.z}},
                             {"albedo", {u.albedo.x, u.albedo.y, u.albedo.z}}};
    }
    c["fit_relative_sd"] = sd;
  }
  write_profile_document(result.profile_path, doc);

  // The written profile must load for printing, table and all; a failure here names the key.
  load_profile(result.profile_path, dirs, ProfileUse::Print);
  if (!checkpoint_dir.empty()) {
    std::error_code ignored;  // a checkpoint left behind is harmless: the next fit replaces it
    fs::remove_all(checkpoint_dir, ignored);
  }
  if (log)
    *log << "wrote " << result.profile_path.string() << " and " << result.table_path.string()
         << "\n";
  return result;
}

int calibrate_command(const CalibrateOptions& options, std::ostream& log,
                      Interrupter& interrupter) {
  calibrate(options, interrupter, &log);
  return 0;
}

}  // namespace unscatter
