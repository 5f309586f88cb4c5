#include "calibration/calibrate.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "calibration/calibration_chart.h"
#include "calibration/material_fit.h"
#include "calibration/reflectance_mc.h"
#include "core/color/color.h"
#include "core/common/error.h"
#include "formats/cmykw_table_io.h"
#include "formats/measured_patches_io.h"
#include "formats/profile_json.h"
#include "tests/test_support.h"

namespace unscatter {
namespace {

namespace fs = std::filesystem;
using testing::read_file;
using testing::ScopedEnv;
using testing::write_file;

fs::path shipped_dir() {
  return testing::source_dir() / "driver" / "profiles";
}

// Every file under `dir` with its contents, to prove a folder untouched.
std::map<fs::path, std::string> snapshot(const fs::path& dir) {
  std::map<fs::path, std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(dir))
    if (entry.is_regular_file()) files[entry.path()] = read_file(entry.path());
  return files;
}

// Expects `call` to throw E with a message containing every one of `parts`.
template <typename E, typename F>
void expect_error(F call, std::initializer_list<std::string> parts) {
  try {
    call();
    ADD_FAILURE() << "no exception";
  } catch (const E& e) {
    const std::string message = e.what();
    for (const std::string& part : parts)
      EXPECT_NE(message.find(part), std::string::npos) << "'" << part << "' not in: " << message;
  }
}

// ---------------------------------------------------------------------------------------------
// The shipped reference profile is this command's output.

TEST(Calibrate, ReducedRunReproducesTheShippedJ750) {
  const PrinterProfile shipped =
      load_profile(shipped_dir() / "j750.json", {shipped_dir()}, ProfileUse::Print);
  ASSERT_EQ(shipped.cmykw.size, 33);

  testing::TempDir tmp;
  CalibrateOptions options;
  options.base = "polyjet-base";
  options.profile_dirs = {shipped_dir()};
  options.out = tmp.path / "j750.json";
  options.table_size = 17;  // every other node of the shipped 33
  options.mixture_levels = shipped.mixture_levels;
  options.reflectance_model = ReflectanceModel::MonteCarlo;
  // The shipped halftone coverage, not fitted again (the fit has its own reduced test below):
  // the table and gamut are built on it.
  options.tonal_model = TonalModel::Halftone;
  ASSERT_FALSE(shipped.coverage.empty());
  options.coverage = shipped.coverage;
  options.check_colorchecker = false;
  options.name = "Stratasys J750 (reference)";
  std::ostringstream log;
  ASSERT_EQ(calibrate_command(options, log), 0);
  EXPECT_NE(log.str().find("wrote"), std::string::npos) << log.str();
  EXPECT_NE(log.str().find("R_mc: 25 albedos"), std::string::npos) << log.str();

  // The traced R_mc is the shipped one, number for number (the comment names another --out).
  const MonteCarloCurve traced =
      read_monte_carlo_curve(tmp.path / "j750.data" / "reflectance_mc.tsv");
  const MonteCarloCurve shipped_curve =
      read_monte_carlo_curve(shipped_dir() / "j750.data" / "reflectance_mc.tsv");
  EXPECT_EQ(traced.albedo, shipped_curve.albedo);
  EXPECT_EQ(traced.reflectance, shipped_curve.reflectance);

  const PrinterProfile reduced = load_profile(options.out, {shipped_dir()}, ProfileUse::Print);
  EXPECT_EQ(reduced.id, "j750");
  // The gamut comes from the mixtures and the curve, not the table's size: the shipped one.
  ASSERT_FALSE(shipped.gamut.empty()) << "j750 should store its gamut (calibration.gamut)";
  EXPECT_EQ(reduced.gamut.max_chroma, shipped.gamut.max_chroma);
  EXPECT_EQ(reduced.gamut.min_lightness, shipped.gamut.min_lightness);
  EXPECT_EQ(reduced.gamut.max_lightness, shipped.gamut.max_lightness);
  EXPECT_EQ(reduced.name, shipped.name);
  EXPECT_EQ(reduced.mixture_levels, shipped.mixture_levels);
  for (const Material& m : shipped.materials) {
    const Material& r = reduced.material(m.role);
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(r.albedo[c], m.albedo[c], 1e-9) << role_name(m.role) << " channel " << c;
      EXPECT_EQ(r.sigma_t[c], m.sigma_t[c]);
    }
  }

  // Common nodes: reduced (r, g, b) = shipped (2r, 2g, 2b). Each table is fitted to its own
  // cells, so nodes agree roughly, not exactly; what they show must agree closely.
  const CmykwMixture model(reduced, ReflectanceCurve::from_table(traced.table()));
  const size_t n = 17, N = 33;
  double max_fraction = 0.0, sum_fraction = 0.0, max_colour = 0.0, sum_colour = 0.0;
  for (size_t b = 0; b < n; ++b)
    for (size_t g = 0; g < n; ++g)
      for (size_t r = 0; r < n; ++r) {
        const Cmykw& a = reduced.cmykw.nodes[(b * n + g) * n + r];
        const Cmykw& s = shipped.cmykw.nodes[(2 * b * N + 2 * g) * N + 2 * r];
        double d = 0.0;
        for (size_t i = 0; i < kMixingMaterials; ++i)
          d = std::max(d, double(std::abs(a[i] - s[i])));
        max_fraction = std::max(max_fraction, d);
        sum_fraction += d;
        const double e = ciede2000(linear_rgb_to_lab(model.predict_linear_rgb(a)),
                                   linear_rgb_to_lab(model.predict_linear_rgb(s)));
        max_colour = std::max(max_colour, e);
        sum_colour += e;
      }
  const double count = static_cast<double>(n * n * n);
  std::printf(
      "reduced vs shipped on %zu common nodes: fractions max %.4f mean %.5f; "
      "colour dE00 max %.3f mean %.4f\n",
      n * n * n, max_fraction, sum_fraction / count, max_colour, sum_colour / count);
  EXPECT_LT(sum_fraction / count, 0.01);
  EXPECT_LT(sum_colour / count, 0.25);
  EXPECT_LT(max_colour, 3.0);
}

TEST(Calibrate, ShippedJ750RecordsHowItWasMade) {
  const nlohmann::json doc = nlohmann::json::parse(read_file(shipped_dir() / "j750.json"));
  EXPECT_EQ(doc.at("inherits"), "polyjet-base");
  EXPECT_EQ(doc.at("mapping").at("reflectance_model"), "monte-carlo");
  EXPECT_EQ(doc.at("mapping").at("table"), "j750.data/cmykw_table.tsv");
  const nlohmann::json& calibration = doc.at("calibration");
  const std::string command = calibration.at("command");
  const int levels = doc.at("mapping").at("mixture_levels");
  const int size = calibration.at("table_size");
  EXPECT_NE(command.find("unscatter calibrate --base polyjet-base --out driver/profiles/j750.json"),
            std::string::npos);
  EXPECT_NE(command.find("--table-size " + std::to_string(size)), std::string::npos);
  EXPECT_NE(command.find("--mixture-levels " + std::to_string(levels)), std::string::npos);
  EXPECT_EQ(calibration.at("seed"), 0);
  EXPECT_NE(command.find("--reflectance monte-carlo"), std::string::npos);
  EXPECT_EQ(calibration.at("reflectance_curve"), "j750.data/reflectance_mc.tsv");
  EXPECT_EQ(calibration.at("curve_spp"), CalibrateOptions{}.curve_spp);
  EXPECT_EQ(read_monte_carlo_curve(shipped_dir() / "j750.data" / "reflectance_mc.tsv").albedo,
            monte_carlo_curve_albedos());
  EXPECT_EQ(read_cmykw_table(shipped_dir() / "j750.data" / "cmykw_table.tsv").size, size);
  // The halftone-aware tonal model: its coverage, the patches and residuals it came from.
  EXPECT_NE(command.find("--tonal-model halftone"), std::string::npos);
  EXPECT_EQ(calibration.at("tonal_model"), "halftone");
  EXPECT_EQ(calibration.at("halftone_coverage"), "j750.data/halftone_coverage.tsv");
  EXPECT_EQ(calibration.at("halftone_patches"), "j750.data/halftone_patches.tsv");
  EXPECT_LE(calibration.at("residual_de00").at("colorchecker_mean").get<double>(), 0.7);
  EXPECT_LE(calibration.at("residual_de00").at("colorchecker_max").get<double>(), 2.0);
  EXPECT_GT(calibration.at("patch_spp").get<int>(), 0);
  // Small enough to ship in the repository.
  EXPECT_LT(fs::file_size(shipped_dir() / "j750.data" / "cmykw_table.tsv"), 1500000u);
}

// A reduced halftone calibration: the fit and the check run, their files are written beside
// the table, the profile records them and loads with the fitted coverage.
TEST(Calibrate, HalftoneTonalModelIsFittedRecordedAndLoaded) {
  testing::TempDir tmp;
  CalibrateOptions options;
  options.base = "polyjet-base";
  options.profile_dirs = {shipped_dir()};
  options.out = tmp.path / "halftone.json";
  options.table_size = 5;
  options.mixture_levels = 4;
  options.reflectance_model = ReflectanceModel::MonteCarlo;
  options.monte_carlo_curve =
      read_monte_carlo_curve(shipped_dir() / "j750.data" / "reflectance_mc.tsv").table();
  options.tonal_model = TonalModel::Halftone;
  options.halftone.block.width_mm = 6.0;
  options.halftone.block.thickness_mm = 2.0;
  options.halftone.block.sensor_mm = 1.0;
  options.halftone.block.spp = 4;
  options.halftone.knots = {0.25};
  options.halftone.pairs = {{0.0625f, 0, 0, 0.25f, 0.6875f}};
  std::ostringstream log;
  const CalibrationResult result = calibrate(options, null_interrupter(), &log);
  EXPECT_NE(log.str().find("halftone coverage fitted"), std::string::npos) << log.str();
  EXPECT_NE(log.str().find("ColorChecker, halftoned patches"), std::string::npos) << log.str();
  ASSERT_EQ(result.halftone_fit.patches.size(), 5u);
  ASSERT_EQ(result.halftone_check.size(), 24u);

  const nlohmann::json doc = nlohmann::json::parse(read_file(options.out));
  const nlohmann::json& c = doc.at("calibration");
  EXPECT_NE(c.at("command").get<std::string>().find("--tonal-model halftone --patch-spp 4"),
            std::string::npos);
  EXPECT_EQ(c.at("tonal_model"), "halftone");
  EXPECT_EQ(c.at("halftone_coverage"), "halftone.data/halftone_coverage.tsv");
  EXPECT_EQ(c.at("patch_spp"), 4);
  EXPECT_TRUE(c.at("residual_de00").contains("fit_mean"));
  EXPECT_TRUE(c.at("residual_de00").contains("colorchecker_max"));
  const std::string patches = read_file(tmp.path / "halftone.data" / "halftone_patches.tsv");
  EXPECT_NE(patches.find("\nfit\tcyan 0.25\t"), std::string::npos) << patches;
  EXPECT_NE(patches.find("\nfit\tmix cyan 1/16 + black 0.25\t"), std::string::npos);
  EXPECT_NE(patches.find("\ncheck\tcolorchecker 24 black 2\t"), std::string::npos);

  const PrinterProfile loaded = load_profile(options.out, {shipped_dir()}, ProfileUse::Print);
  EXPECT_EQ(loaded.coverage.knots, result.halftone_fit.coverage.knots);
  for (int i = 0; i < 4; ++i)
    EXPECT_EQ(loaded.coverage.effective[size_t(i)],
              result.halftone_fit.coverage.effective[size_t(i)]);
  EXPECT_EQ(loaded.coverage.sharing, result.halftone_fit.coverage.sharing);
}

// ---------------------------------------------------------------------------------------------
// Albedos

// A chart of a few pure patches (its patches.csv), "printed and measured" by a synthetic printer.
struct MeasuredChart {
  fs::path chart_csv, measured_csv;
  PrinterProfile printer;
};

MeasuredChart measured_small_chart(const fs::path& dir, const PrinterProfile& j750) {
  CalibrationChart chart = make_calibration_chart(j750);
  std::vector<CalibrationPatch> keep;
  for (const CalibrationPatch& p : chart.patches)
    if (p.name == "white" || p.name.find("100%") != std::string::npos ||
        (p.layer && p.layer_mm == 0.5))
      keep.push_back(p);
  chart.patches = keep;
  MeasuredChart m;
  m.chart_csv = dir / "patches.csv";
  write_file(m.chart_csv, calibration_chart_csv(chart, j750));
  m.printer = synthetic_printer(j750, 0.05, 0.2, 3);
  const std::vector<glm::dvec3> truth =
      predict_chart_patches(j750, keep, chart_patch_block(chart.options, 16, 9), &m.printer);
  m.measured_csv = dir / "measured.csv";
  write_measured_patches(measure_with_noise(keep, truth, 0.3, 4), m.measured_csv, "synthetic");
  return m;
}

// calibrate --measured end to end at a handful of paths: the fit runs, the child profile holds
// the fitted sigma_t and albedo, records the fit and loads for printing; the appearance moved
// toward the measurement (the parameters' recovery is material_fit_test's and the bench's).
TEST(Calibrate, MeasuredChartFitsTheMaterialsIntoAChildProfile) {
  testing::TempDir tmp;
  const PrinterProfile j750 = testing::shipped_profile("j750");
  const MeasuredChart m = measured_small_chart(tmp.path, j750);
  CalibrateOptions options;
  options.base = "j750";
  options.profile_dirs = {shipped_dir()};
  options.out = tmp.path / "fitted.json";
  options.table_size = 5;
  options.mixture_levels = 4;
  options.reflectance_model = ReflectanceModel::MonteCarlo;
  options.measured = m.measured_csv;
  options.chart = m.chart_csv;
  options.material_fit.block.spp = 16;
  options.material_fit.sweeps = 2;
  std::ostringstream log;
  const CalibrationResult result = calibrate(options, null_interrupter(), &log);
  EXPECT_NE(log.str().find("materials fitted"), std::string::npos) << log.str();
  EXPECT_NE(log.str().find("cyan 0.5 mm on black"), std::string::npos) << log.str();
  const PrinterProfile fitted = load_profile(options.out, {shipped_dir()}, ProfileUse::Print);
  const glm::dvec3 cyan_fitted =
      result.material_fit.materials[size_t(j750.material_index(MaterialRole::Cyan))].sigma_t;
  for (int c = 0; c < 3; ++c)  // written with 9 digits
    EXPECT_NEAR(fitted.material(MaterialRole::Cyan).sigma_t[c], cyan_fitted[c],
                1e-7 * cyan_fitted[c]);
  EXPECT_NE(fitted.material(MaterialRole::Cyan).sigma_t, j750.material(MaterialRole::Cyan).sigma_t);
  EXPECT_EQ(fitted.material(MaterialRole::Clear).sigma_t,
            j750.material(MaterialRole::Clear).sigma_t);
  const MaterialFitSummary summary = summarize_material_fit(result.material_fit);
  EXPECT_LT(summary.mean_after, 0.6 * summary.mean_before) << log.str();
  const nlohmann::json doc = nlohmann::json::parse(read_file(options.out));
  EXPECT_EQ(doc["inherits"], "j750");
  EXPECT_EQ(doc["calibration"]["measured"], "measured.csv");
  EXPECT_EQ(doc["calibration"]["fit_spp"], 16);
  EXPECT_TRUE(doc["calibration"]["residual_de00"].contains("measured_mean"));
  EXPECT_NE(doc["calibration"]["command"].get<std::string>().find("--measured"), std::string::npos);
  const std::string tsv = read_file(tmp.path / "fitted.data" / "material_fit.tsv");
  EXPECT_NE(tsv.find("cyan 0.5 mm on white"), std::string::npos);
}

// Cancels when a stage whose name starts with `stage` begins: a fit stopped at a known place.
class CancelAtStage : public Interrupter {
 public:
  explicit CancelAtStage(std::string stage) : stage_(std::move(stage)) {}
  void start(const char* stage) override {
    if (std::string(stage).rfind(stage_, 0) == 0) cancel_ = true;
  }
  bool wasInterrupted(int) override { return cancel_; }

 private:
  std::string stage_;
  bool cancel_ = false;
};

// A material fit stopped in its second sweep keeps its checkpoint beside the profile, and
// `--resume` ends with the same profile, byte for byte, as the fit never stopped; a resume
// without a checkpoint, of other settings, or without --measured is refused.
TEST(Calibrate, StoppedMaterialFitResumesToTheSameProfile) {
  testing::TempDir tmp;
  const PrinterProfile j750 = testing::shipped_profile("j750");
  const MeasuredChart m = measured_small_chart(tmp.path, j750);
  auto options_for = [&](const fs::path& out) {
    CalibrateOptions options;
    options.base = "j750";
    options.profile_dirs = {shipped_dir()};
    options.out = out;
    options.table_size = 5;
    options.mixture_levels = 4;
    options.measured = m.measured_csv;
    options.chart = m.chart_csv;
    options.material_fit.block.spp = 4;
    options.material_fit.sweeps = 2;
    options.command = "unscatter calibrate (the same for every run)";  // not the --out path
    return options;
  };
  const fs::path whole = tmp.path / "whole" / "fitted.json";
  calibrate(options_for(whole));
  EXPECT_FALSE(fs::exists(material_fit_checkpoint_dir(whole))) << "a finished fit's checkpoint";

  const fs::path stopped = tmp.path / "stopped" / "fitted.json";
  const fs::path checkpoint = material_fit_checkpoint_dir(stopped);
  CancelAtStage second_sweep("fit materials, sweep 2/2");
  EXPECT_THROW(calibrate(options_for(stopped), second_sweep), CancelledError);
  EXPECT_FALSE(fs::exists(stopped));
  ASSERT_TRUE(fs::exists(checkpoint / "state.json"));
  const nlohmann::json state = nlohmann::json::parse(read_file(checkpoint / "state.json"));
  EXPECT_EQ(state["sweeps_done"], 0);
  EXPECT_EQ(state["steps_done"], 5);

  CalibrateOptions other = options_for(stopped);
  other.resume = true;
  other.material_fit.block.spp = 8;
  expect_error<InputError>([&] { calibrate(other); },
                           {"was started on other patch blocks (--fit-spp", "without --resume"});
  other = options_for(tmp.path / "elsewhere" / "fitted.json");
  other.resume = true;
  expect_error<InputError>([&] { calibrate(other); }, {"no unfinished material fit"});
  other = options_for(stopped);
  other.resume = true;
  other.measured.clear();
  expect_error<InputError>([&] { calibrate(other); }, {"--resume", "--measured"});
  ASSERT_TRUE(fs::exists(checkpoint / "state.json")) << "a refused resume removed the checkpoint";

  CalibrateOptions resume = options_for(stopped);
  resume.resume = true;
  std::ostringstream log;
  calibrate(resume, null_interrupter(), &log);
  EXPECT_NE(log.str().find("resumed after 5 of 10 material steps"), std::string::npos) << log.str();
  EXPECT_FALSE(fs::exists(checkpoint));
  auto same_as_whole = [&](const fs::path& profile, const std::string& what) {
    EXPECT_EQ(read_file(profile), read_file(whole)) << what;
    for (const char* data : {"cmykw_table.tsv", "gamut.tsv", "material_fit.tsv"})
      EXPECT_EQ(read_file(profile.parent_path() / "fitted.data" / data),
                read_file(tmp.path / "whole" / "fitted.data" / data))
          << what << ": " << data;
  };
  same_as_whole(stopped, "resumed after 5 of 10 steps");

  // Killed before its first step (settings.json, no state.json): --resume starts the fit over.
  const fs::path early = tmp.path / "early" / "fitted.json";
  CancelAtStage first_sweep("fit materials, sweep 1/2");
  EXPECT_THROW(calibrate(options_for(early), first_sweep), CancelledError);
  ASSERT_TRUE(fs::exists(material_fit_checkpoint_dir(early) / "settings.json"));
  ASSERT_FALSE(fs::exists(material_fit_checkpoint_dir(early) / "state.json"));
  CalibrateOptions again = options_for(early);
  again.resume = true;
  calibrate(again);
  same_as_whole(early, "resumed before its first step");

  // Without --resume an unfinished fit is replaced, and the log says so.
  const fs::path stale = tmp.path / "stale" / "fitted.json";
  EXPECT_THROW(calibrate(options_for(stale), second_sweep), CancelledError);
  std::ostringstream replaced;
  calibrate(options_for(stale), null_interrupter(), &replaced);
  EXPECT_NE(replaced.str().find("removing the unfinished material fit"), std::string::npos)
      << replaced.str();
  EXPECT_FALSE(fs::exists(material_fit_checkpoint_dir(stale)));
  same_as_whole(stale, "started over");
}

// A measurement of another chart is refused before anything is fitted or written, naming the
// file, the patch and the chart; so is one that leaves patches out.
TEST(Calibrate, MeasurementsOfAnotherChartAreRefused) {
  testing::TempDir tmp;
  const PrinterProfile j750 = testing::shipped_profile("j750");
  CalibrationChart chart = make_calibration_chart(j750);
  chart.patches.resize(3);
  write_file(tmp.path / "patches.csv", calibration_chart_csv(chart, j750));
  auto run = [&](const std::string& measured) {
    write_file(tmp.path / "measured.csv", measured);
    CalibrateOptions options;
    options.base = "j750";
    options.profile_dirs = {shipped_dir()};
    options.out = tmp.path / "out" / "fitted.json";
    options.measured = tmp.path / "measured.csv";
    options.chart = tmp.path / "patches.csv";
    calibrate(options);
  };
  const std::string file = (tmp.path / "measured.csv").string();
  expect_error<InputError>(
      [&] {
        run("SAMPLE_ID,SAMPLE_NAME,LAB_L,LAB_A,LAB_B\n1,white,90,0,0\n2,cyan 100%,50,-30,-40\n"
            "3,cyan 50%,50,60,0\n4,extra,50,0,0\n");
      },
      {file + ":5: patch 4 is not on the chart", "patches.csv has patches 1..3"});
  expect_error<InputError>(
      [&] {
        run("SAMPLE_ID,SAMPLE_NAME,LAB_L,LAB_A,LAB_B\n1,white,90,0,0\n2,cyan 50%,50,-30,-40\n"
            "3,cyan 100%,50,60,0\n");
      },
      {file + ":3: patch 2 is 'cyan 50%' here but 'cyan 100%' on the chart"});
  expect_error<InputError>(
      [&] { run("SAMPLE_ID,LAB_L,LAB_A,LAB_B\n1,90,0,0\n"); },
      {file + ": 2 of the chart's 3 patches are not measured: 2 (cyan 100%), 3 (cyan 50%)"});
  EXPECT_FALSE(fs::exists(tmp.path / "out"));
  // The command line says the same.
  std::string output;
  EXPECT_NE(testing::run_unscatter("calibrate --base j750 --measured " + file + " --chart " +
                                       (tmp.path / "patches.csv").string() + " --out " +
                                       (tmp.path / "out" / "fitted.json").string(),
                                   &output),
            0);
  EXPECT_NE(output.find("are not measured"), std::string::npos) << output;
  EXPECT_FALSE(fs::exists(tmp.path / "out"));
}

TEST(Calibrate, AlbedosInvertTheCurveAtTheDisplayColours) {
  const ReflectanceCurve R = ReflectanceCurve::eq4();
  const glm::dvec3 white = albedo_from_display(R, {240, 240, 240});
  EXPECT_NEAR(white.x, 0.99947, 5e-6);
  const glm::dvec3 cyan = albedo_from_display(R, {0, 90, 158});
  EXPECT_NEAR(cyan.x, 0.069, 1e-3);  // red 0, clamped to linear 0.001
  EXPECT_NEAR(R(cyan.y), srgb8_to_linear(0, 90, 158).y, 1e-12);
  EXPECT_NEAR(R(cyan.z), srgb8_to_linear(0, 90, 158).z, 1e-12);
}

TEST(Calibrate, MonteCarloNeedsItsCurve) {
  CalibrateOptions options;
  options.reflectance_model = ReflectanceModel::MonteCarlo;
  expect_error<Error>([&] { calibration_curve(options); }, {"R_mc"});
  options.monte_carlo_curve = {{0.0, 0.0}, {0.5, 0.1}, {1.0, 0.96}};
  EXPECT_EQ(calibration_curve(options).model(), ReflectanceModel::MonteCarlo);
  EXPECT_EQ(parse_reflectance_model("monte-carlo"), ReflectanceModel::MonteCarlo);
  EXPECT_STREQ(reflectance_model_name(ReflectanceModel::ElekEq4), "elek2017-eq4");
  EXPECT_THROW(parse_reflectance_model("eq4"), Error);
}

// ---------------------------------------------------------------------------------------------
// Measured patches

TEST(Calibrate, MeasuredPatchesOverrideTheDisplayColours) {
  testing::TempDir tmp;
  const fs::path csv = tmp.path / "patches.csv";
  write_file(csv,
             "# measured on a spectrophotometer, D65\n"
             "material,R,G,B\n"
             "white, 250, 250, 250\n"
             "VeroCyan-V,10,95,160\n");
  CalibrateOptions options;
  options.profile_dirs = {shipped_dir()};
  options.out = tmp.path / "measured.json";
  options.table_size = 5;
  options.mixture_levels = 6;
  options.patches = csv;
  const CalibrationResult result = calibrate(options);
  const ReflectanceCurve R = ReflectanceCurve::eq4();
  EXPECT_EQ(result.display_srgb[4], (std::array<int, 3>{250, 250, 250}));
  EXPECT_NEAR(result.albedo[4].x, albedo_from_display(R, {250, 250, 250}).x, 1e-15);
  EXPECT_NEAR(result.albedo[0].x, albedo_from_display(R, {10, 95, 160}).x, 1e-15);
  // Magenta was not measured: the base's display colour stands.
  EXPECT_EQ(result.display_srgb[1], (std::array<int, 3>{166, 33, 98}));

  const PrinterProfile p = load_profile(options.out, {shipped_dir()}, ProfileUse::Print);
  EXPECT_EQ(p.id, "measured");
  EXPECT_EQ(p.material(MaterialRole::White).display_srgb, (std::array<int, 3>{250, 250, 250}));
  EXPECT_EQ(p.material(MaterialRole::Clear).albedo, glm::dvec3(0.0));  // from the base
  EXPECT_EQ(p.cmykw.size, 5);
  const nlohmann::json doc = nlohmann::json::parse(read_file(options.out));
  EXPECT_EQ(doc.at("calibration").at("display_colors"), "patches patches.csv");
  EXPECT_FALSE(doc.at("materials").at("magenta").contains("display_srgb"));
}

TEST(Calibrate, BadPatchFilesNameTheLine) {
  testing::TempDir tmp;
  const PrinterProfile base =
      load_profile(shipped_dir() / "polyjet-base.json", {shipped_dir()}, ProfileUse::Base);
  const fs::path csv = tmp.path / "p.csv";
  const auto check = [&](const std::string& text, std::initializer_list<std::string> parts) {
    write_file(csv, text);
    expect_error<InputError>([&] { read_patch_colors(csv, base); }, parts);
  };
  check("cyan,1,2,3\nteal,1,2,3\n", {"p.csv:2", "unknown material 'teal'", "magenta"});
  check("clear,1,2,3\n", {"p.csv:1", "clear"});
  check("cyan,1,2,300\n", {"p.csv:1", "channel B", "0..255"});
  check("cyan,1,2\n", {"p.csv:1", "4 fields"});
  check("cyan,1,2,3\n# again\nCyan,4,5,6\n", {"p.csv:3", "second patch for cyan"});
  expect_error<InputError>([&] { read_patch_colors(tmp.path / "missing.csv", base); },
                           {"missing.csv"});
  write_file(csv, "Material, R, G, B\nBLACK, 20, 20, 22\n");
  const auto colors = read_patch_colors(csv, base);
  ASSERT_EQ(colors.size(), 1u);
  EXPECT_EQ(colors.at(MaterialRole::Black), (std::array<int, 3>{20, 20, 22}));
}

// ---------------------------------------------------------------------------------------------
// Where the child profile goes and what it inherits

TEST(Calibrate, InheritsABaseOutsideTheProfileFoldersByRelativePath) {
  testing::TempDir tmp;
  fs::create_directories(tmp.path / "bases");
  fs::create_directories(tmp.path / "mine");
  fs::copy_file(shipped_dir() / "polyjet-base.json", tmp.path / "bases" / "my-base.json");
  CalibrateOptions options;
  options.base = (tmp.path / "bases" / "my-base.json").string();
  options.profile_dirs = {tmp.path / "nowhere"};
  options.out = tmp.path / "mine" / "Printer 2.json";
  options.table_size = 3;
  options.mixture_levels = 4;
  calibrate(options);
  const nlohmann::json doc = nlohmann::json::parse(read_file(options.out));
  EXPECT_EQ(doc.at("inherits"), "../bases/my-base");
  EXPECT_EQ(doc.at("id"), "printer-2");
  EXPECT_TRUE(fs::is_regular_file(tmp.path / "mine" / "Printer 2.data" / "cmykw_table.tsv"));
  const PrinterProfile p = load_profile(options.out, options.profile_dirs, ProfileUse::Print);
  EXPECT_EQ(p.tray_mm[0], 490.0);
  // No temporary files are left behind.
  for (const auto& entry : fs::recursive_directory_iterator(tmp.path))
    EXPECT_EQ(entry.path().string().find(".partial"), std::string::npos) << entry.path();
}

TEST(Calibrate, RefusesToOverwriteItsBase) {
  testing::TempDir tmp;
  fs::copy_file(shipped_dir() / "polyjet-base.json", tmp.path / "base.json");
  CalibrateOptions options;
  options.base = (tmp.path / "base.json").string();
  options.profile_dirs = {tmp.path};
  options.out = tmp.path / "base.json";
  expect_error<OutputError>([&] { calibrate(options); }, {"base profile itself"});
  options.out = tmp.path / "child.json";
  options.table_size = 1;
  EXPECT_THROW(calibrate(options), Error);
}

// ---------------------------------------------------------------------------------------------
// Without --out: a user profile

TEST(Calibrate, WithoutOutWritesAUserProfileInheritingTheBase) {
  testing::TempDir config;
  ScopedEnv xdg("XDG_CONFIG_HOME", config.path.string());
  ScopedEnv extra("UNSCATTER_PROFILE_PATH", std::nullopt);
  const fs::path user = config.path / "unscatter" / "profiles";
  ASSERT_EQ(user_profile_dir(), user);
  const auto vendor_before = snapshot(shipped_dir());

  CalibrateOptions options;  // base polyjet-base, found through default_profile_dirs()
  options.table_size = 3;
  options.mixture_levels = 4;
  std::ostringstream log;
  const CalibrationResult result = calibrate(options, null_interrupter(), &log);

  EXPECT_EQ(result.profile_path, user / "polyjet-base-calibrated.json");
  EXPECT_EQ(result.table_path, user / "polyjet-base-calibrated.data" / "cmykw_table.tsv");
  EXPECT_TRUE(fs::is_regular_file(result.table_path));
  const nlohmann::json doc = nlohmann::json::parse(read_file(result.profile_path));
  EXPECT_EQ(doc.at("id"), "polyjet-base-calibrated");
  EXPECT_EQ(doc.at("inherits"), "polyjet-base");  // by name, resolved through the folders
  EXPECT_EQ(doc.at("mapping").at("table"), "polyjet-base-calibrated.data/cmykw_table.tsv");
  // The recorded command reruns to the same place: it has no --out to pin a user's path.
  const std::string command = doc.at("calibration").at("command");
  EXPECT_EQ(command.find("--out"), std::string::npos) << command;

  // The vendor's files are untouched, and the new profile is found by id like any other.
  EXPECT_EQ(snapshot(shipped_dir()), vendor_before);
  const auto dirs = default_profile_dirs();
  const fs::path found = find_profile("polyjet-base-calibrated", dirs);
  EXPECT_EQ(found, result.profile_path);
  const ResolvedProfile r = resolve_profile(found, dirs);
  ASSERT_TRUE(r.printable) << r.print_error;
  ASSERT_EQ(r.chain.size(), 2u);
  EXPECT_EQ(r.chain[1].filename(), "polyjet-base.json");
  for (const ProfileValue& v : r.values) {
    if (v.key == "materials.white.albedo") {
      EXPECT_EQ(v.source, result.profile_path);
    }
    if (v.key == "tray") {
      EXPECT_EQ(v.source.filename(), "polyjet-base.json");
    }
  }

  // An explicit id names the file; a second run replaces its own earlier output.
  options.id = "my-j750";
  EXPECT_EQ(calibrate(options).profile_path, user / "my-j750.json");
  EXPECT_EQ(calibrate(options).profile_path, user / "my-j750.json");
  EXPECT_EQ(load_profile(user / "my-j750.json", dirs, ProfileUse::Print).id, "my-j750");
}

TEST(Calibrate, WithoutOutRefusesWhenThereIsNoUserFolder) {
  ScopedEnv xdg("XDG_CONFIG_HOME", std::nullopt);
  ScopedEnv home("HOME", std::nullopt);
  CalibrateOptions options;
  options.profile_dirs = {shipped_dir()};
  options.table_size = 3;
  options.mixture_levels = 4;
  expect_error<OutputError>([&] { calibrate(options); }, {"no user profile folder", "--out"});
}

TEST(Calibrate, WithoutOutNeverWritesIntoAVendorFolder) {
  // XDG_CONFIG_HOME=/usr/share makes the "user" folder the system bundle.
  ScopedEnv xdg("XDG_CONFIG_HOME", "/usr/share");
  ASSERT_EQ(user_profile_dir(), system_profile_dir());
  CalibrateOptions options;
  options.profile_dirs = {shipped_dir()};
  options.table_size = 3;
  options.mixture_levels = 4;
  expect_error<OutputError>([&] { calibrate(options); },
                            {system_profile_dir().string(), "read-only vendor profile folder"});
}

TEST(Calibrate, RejectsABadIdBeforeWritingAnything) {
  testing::TempDir tmp;
  CalibrateOptions options;
  options.profile_dirs = {shipped_dir()};
  options.out = tmp.path / "x.json";
  options.id = "My Printer";
  expect_error<Error>([&] { calibrate(options); }, {"'My Printer' is not a valid profile id"});
  EXPECT_TRUE(fs::is_empty(tmp.path));
}

// ---------------------------------------------------------------------------------------------
// The table file

TEST(CmykwTableFile, RoundTripsToFiveDecimals) {
  CmykwTable table;
  table.size = 2;
  table.nodes = {{0, 0, 0, 0, 1},
                 {0.123456f, 0.2f, 0, 0, 0.676544f},
                 {1, 0, 0, 0, 0},
                 {0, 0.5f, 0.5f, 0, 0},
                 {0.000004f, 0, 0, 0.99999f, 0.000006f},
                 {0.2f, 0.2f, 0.2f, 0.2f, 0.2f},
                 {0, 0, 1, 0, 0},
                 {0, 0, 0, 1, 0}};
  testing::TempDir tmp;
  const fs::path path = tmp.path / "t.tsv";
  write_cmykw_table(table, path, "two lines\nof comment");
  const std::string text = read_file(path);
  EXPECT_EQ(text.rfind("# two lines\n# of comment\n", 0), 0u) << text;
  EXPECT_NE(text.find("\nsize 2\n0 0 0 0 1\n0.12346 0.2 0 0 0.67654\n"), std::string::npos) << text;
  const CmykwTable back = read_cmykw_table(path);
  ASSERT_EQ(back.size, 2);
  ASSERT_EQ(back.nodes.size(), 8u);
  for (size_t k = 0; k < 8; ++k)
    for (size_t i = 0; i < kMixingMaterials; ++i)
      EXPECT_NEAR(back.nodes[k][i], table.nodes[k][i], 5e-6) << k << " " << i;
  // What the file holds, bit for bit, without writing it.
  EXPECT_EQ(as_written(table).nodes, back.nodes);
}

TEST(CmykwTableFile, RejectsMalformedFilesNamingTheLine) {
  testing::TempDir tmp;
  const fs::path path = tmp.path / "bad.tsv";
  const std::string good = "0 0 0 0 1\n";
  std::string eight;
  for (int i = 0; i < 8; ++i) eight += good;
  const auto check = [&](const std::string& text, std::initializer_list<std::string> parts) {
    write_file(path, text);
    expect_error<ProfileError>([&] { read_cmykw_table(path); }, parts);
  };
  check("# nothing\n", {"bad.tsv:2", "size N"});
  check("sizes 2\n" + eight, {"bad.tsv:1", "size N"});
  check("size 1000\n", {"bad.tsv:1", "not in [2, 256]"});
  check("# c\nsize 2\n" + good, {"bad.tsv:4", "1 of the 8"});
  check("size 2\n" + eight + good, {"bad.tsv:10", "more than the 8"});
  check("size 2\n0 0 0 1\n" + eight, {"bad.tsv:2", "found 4"});
  check("size 2\n0 0 0 0 1 0\n" + eight, {"bad.tsv:2", "more than 5"});
  check("size 2\n" + good + "0 0 x 0 1\n" + eight, {"bad.tsv:3", "not a number: \"x\""});
  check("size 2\n" + good + good + "0 0 -0.5 0.5 1\n", {"bad.tsv:4", "-0.5", "[0, 1]"});
  check("size 2\n" + good + "0.1 0 0 0 1\n", {"bad.tsv:3", "sum to 1.1"});
  expect_error<ProfileError>([&] { read_cmykw_table(tmp.path / "none.tsv"); }, {"none.tsv"});
  // Within 1e-3 of 1 is accepted, and comments may appear between nodes.
  write_file(path, "size 2\n0 0 0 0 0.9995\n# mid\n" + eight.substr(good.size()) + "\n");
  EXPECT_EQ(read_cmykw_table(path).nodes.size(), 8u);
}

}  // namespace
}  // namespace unscatter
