#include "formats/reflectance_curve_io.h"

#include <fstream>
#include <sstream>
#include <string>

#include "core/common/error.h"

namespace unscatter {

ReflectanceCurveRows read_reflectance_curve_tsv(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open the reflectance curve file");
  ReflectanceCurveRows curve;
  std::string line;
  int number = 0;
  bool header = false;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty() || line[0] == '#') continue;
    if (!header) {
      if (line.rfind("albedo\treflectance", 0) != 0)
        throw InputError(path.string() + ":" + std::to_string(number) +
                         ": expected the header \"albedo<TAB>reflectance<TAB>stderr\"");
      header = true;
      continue;
    }
    std::istringstream fields(line);
    double a = 0.0, r = 0.0, se = 0.0;
    if (!(fields >> a >> r >> se))
      throw InputError(path.string() + ":" + std::to_string(number) +
                       ": expected three numbers: albedo, reflectance, stderr");
    curve.albedo.push_back(a);
    curve.reflectance.push_back(r);
    curve.reflectance_stderr.push_back(se);
  }
  if (curve.albedo.size() < 2)
    throw InputError(path.string() + ": a reflectance curve needs at least two rows");
  return curve;
}

}  // namespace unscatter
