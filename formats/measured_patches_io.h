#pragma once
// Measured colours of a calibration chart's patches, as spectrophotometer software exports
// them (X-Rite i1Profiler, ColorPort, Barbieri and others write CSV with CGATS field names):
//
//   SAMPLE_ID,SAMPLE_NAME,LAB_L,LAB_A,LAB_B
//   1,white,93.12,-0.41,2.05
//   2,cyan 100%,48.80,-31.22,-46.10
//
// One header line names the columns (any order, any case; separated by commas, semicolons or
// tabs; fields may be quoted): the patch number (SAMPLE_ID, or id or patch), optionally its
// name (SAMPLE_NAME or name), and either CIELAB D50 (LAB_L, LAB_A, LAB_B) or 8-bit sRGB
// (RGB_R, RGB_G, RGB_B, 0 to 255). Other columns (spectra, XYZ, densities) are ignored. Lines
// starting with '#' and blank lines are skipped.
#include <filesystem>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

namespace unscatter {

/// One measured patch.
struct MeasuredPatch {
  int id = 0;                  ///< the chart's patch number
  std::string name;            ///< as the file names it; empty when it has no name column
  glm::dvec3 lab_d50{0.0};     ///< CIELAB D50, as read or converted from sRGB
  glm::dvec3 linear_rgb{0.0};  ///< linear sRGB (D65), what the predictions are compared in
  int line = 0;                ///< line of the file it came from
};

/// Reads a measurement export; throws InputError naming the file, line and column for a
/// missing header or column, a field that is no number, sRGB outside 0..255, L* outside
/// 0..100, or a patch number given twice.
std::vector<MeasuredPatch> read_measured_patches(const std::filesystem::path& csv);

/// Writes patches as read_measured_patches() reads them (SAMPLE_ID, SAMPLE_NAME, LAB_L, LAB_A,
/// LAB_B), '#' lines from `comment` first; throws OutputError.
void write_measured_patches(const std::vector<MeasuredPatch>& patches,
                            const std::filesystem::path& csv, const std::string& comment = {});

}  // namespace unscatter
