#pragma once
// The full-volume optimization study of paper §3 (Fig. 3 and 4): the cases the paper describes,
// each solved by the optimizer (core/optimize/volume_optimizer.h) and by the heuristics on the
// same test bed, written as a report: predicted faces, the volume as layer images, the errors,
// and study.json,
//   {"cases": [{"name", "rms_optimizer", "rms_heuristic", "iterations", "seconds", ...}, ...]}.
// The bed takes its materials from a profile: sigma_t, albedo (the bulk) and g of the white
// material, the index of refraction, and the profile's reflectance curve R_mc for the mapping
// of appearance to albedo. The report is written to OUT.partial and renamed to OUT at the end;
// every finished case is kept there, so a stopped study resumes with the next case.
#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "core/common/interrupter.h"
#include "core/optimize/test_bed_heuristic.h"
#include "core/optimize/volume_optimizer.h"
#include "core/profile/printer_profile.h"

namespace unscatter {

/// One case of the study.
struct VolumeStudyCase {
  std::string name;  ///< e.g. "one-sided-10mm", "two-sided-0.5mm-rgb"
  TestBedSides sides = TestBedSides::OneSided;
  double thickness_mm = 10.0;
  VolumeMetric metric = VolumeMetric::LinearRgb;
};

/// The paper's cases: one-sided 10 mm in linear RGB and CIE76, two-sided 0.5, 1 and 2.5 mm with
/// conflicting targets in both metrics.
std::vector<VolumeStudyCase> volume_study_cases();

/// How the study runs.
struct VolumeStudyOptions {
  std::filesystem::path out;       ///< the report folder
  std::vector<std::string> cases;  ///< names to run (empty: all)
  int roi = 16;                    ///< region of interest, pixels per side
  int layers = 32;                 ///< depth layers
  std::uint64_t spp = 1024;        ///< paths per sensor and channel of each evaluation
  std::uint64_t final_spp = 4096;  ///< of the independent final predictions
  int iterations = 60;             ///< optimizer iterations (a cap)
  int heuristic_iterations = 15;   ///< heuristic updates
  /// The optimizer's start. White by default: the optimizer then places every absorber itself,
  /// which is what the study asks about (from an extruded target, the deep voxels, which barely
  /// show, keep the start's absorbers).
  VolumeStart start = VolumeStart::White;
  std::uint64_t seed = 0;
  bool resume = false;  ///< keep the finished cases of OUT.partial (same settings only)
  bool force = false;   ///< replace an existing OUT
};

/// What one case measured.
struct VolumeStudyResult {
  std::string name;
  double rms_optimizer = 0.0;
  double rms_heuristic = 0.0;        ///< Algorithm 1 (the compensate loop's update)
  int heuristic_best_iteration = 0;  ///< its best iterate (0: the start)
  double rms_planar = -1.0;          ///< two-sided: the planar update on the two halves; else -1
  double start_rms = 0.0;            ///< the optimizer's start
  int iterations = 0;
  double seconds = 0.0;  ///< the optimizer's, evaluations included
  double seconds_per_iteration = 0.0;
  /// Correlation of the front prediction's error with the back target (two-sided; else 0).
  double imprint_optimizer = 0.0;
  double imprint_heuristic = 0.0;
  /// Share of the optimized volume's absorption (1 - albedo) in the half of the layers nearer
  /// a target face.
  double near_surface_absorption = 0.0;
  std::vector<double> absorption_by_layer;  ///< of the optimized volume, front layer first
  std::vector<double> rms_per_iteration;
};

/// The test bed of `study_case` with the profile's materials, roi and layers (targets included).
SlabTestBed study_test_bed(const PrinterProfile& profile, const VolumeStudyCase& study_case,
                           int roi = 16, int layers = 32);
/// The profile's appearance-to-albedo curve (its R_mc; Eq. 4 for profiles without one).
ReflectanceCurve study_curve(const PrinterProfile& profile);

/// How much the back target shows through on the front: the front appearance less what the
/// front target explains of it (a least-squares line per channel), correlated with the back
/// target over the front pixels and channels.
double front_imprint(const SlabTestBed& bed, const std::vector<glm::dvec3>& appearance);

/// Runs the study (see the top of this file): progress per case and iteration on `log`, stage
/// "test bed" on `interrupter` (CancelledError leaves OUT.partial to resume). Throws Error on bad
/// options, OutputError when OUT exists (without force) or cannot be written.
std::vector<VolumeStudyResult> run_volume_study(const PrinterProfile& profile,
                                                const VolumeStudyOptions& options,
                                                std::ostream& log,
                                                Interrupter& interrupter = null_interrupter());

/// For a resumed run: whether `folder`/settings.json exists; throws Error ("<what>: <folder> was
/// started with other settings") when it holds other settings than `settings`, InputError when
/// it does not parse. (The volume study's and the pair gamut's checkpoints.)
bool check_resume_settings(const std::filesystem::path& folder, const nlohmann::json& settings,
                           const std::string& what);

}  // namespace unscatter
