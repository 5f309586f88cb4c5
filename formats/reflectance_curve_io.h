#pragma once
// The tabulated thick-slab reflectance curve R(albedo) a profile's calibration traced
// (calibration.reflectance_curve, "albedo<TAB>reflectance<TAB>stderr" TSV).
#include <filesystem>
#include <vector>

namespace unscatter {

/// One curve file's rows, albedo as written.
struct ReflectanceCurveRows {
  std::vector<double> albedo;
  std::vector<double> reflectance;
  std::vector<double> reflectance_stderr;
};

/// Reads a curve TSV ('#' comment lines, then the header, then three numbers a row); throws
/// InputError naming the file and line.
ReflectanceCurveRows read_reflectance_curve_tsv(const std::filesystem::path& path);

}  // namespace unscatter
