// The effect scattering compensation relies on (§3, Fig. 2): a black/white edge under the
// surface of a white print looks blurred, and the blur shrinks as the black material moves up
// to the surface.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>

#include "core/halftone/printer_slices.h"
#include "core/job/job.h"
#include "core/predict/surface_prediction.h"
#include "formats/profile_json.h"
#include "tests/test_support.h"

namespace unscatter {
namespace {

// A closed box of size w x d x h mm, corner at the origin, outward winding.
Scene make_box(double w, double d, double h) {
  Scene box;
  box.source_path = "box";
  for (int z = 0; z < 2; ++z)
    for (int y = 0; y < 2; ++y)
      for (int x = 0; x < 2; ++x)
        box.positions.emplace_back(float(x * w), float(y * d), float(z * h));
  box.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                   {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return box;
}

struct EdgeProfile {
  std::vector<double> x;          // sample position across the edge [mm]
  std::vector<double> luminance;  // predicted green channel
};

// A white box whose top, for x < the middle, holds a 0.1 mm layer of black starting `depth_mm`
// under the top surface; returns the prediction along the top face across the edge.
EdgeProfile predict_edge(double depth_mm) {
  const PrinterProfile profile = testing::shipped_profile("j750");
  JobSettings settings = testing::direct_settings();
  settings.placement.up = UpAxis::Z;
  Diagnostics diagnostics;
  const JobState job =
      prepare_job(make_box(3.0, 1.2, 1.5), profile, settings, null_interrupter(), diagnostics);
  const int white = profile.material_index(MaterialRole::White);
  const int black = profile.material_index(MaterialRole::Black);
  const double coat = profile.clear_coat_mm;
  const double top = coat + 1.5, middle = coat + 1.5;  // box from coat to coat + size
  MaterialGridBuilder builder(job.printer, profile);
  for (int k = 0; k < job.printer.nz; ++k) {
    MaterialSlice slice =
        halftone_slice(job.grid, *job_solution_volume(job), profile, job.printer, job.halftone, k);
    const double z = (k + 0.5) * job.printer.layer_mm;
    const double depth = top - z;
    for (int row = 0; row < slice.height; ++row)
      for (int i = 0; i < slice.width; ++i) {
        uint8_t& label = slice.labels[size_t(row) * size_t(slice.width) + size_t(i)];
        if (label == kEmptyVoxel || label == uint8_t(profile.material_index(MaterialRole::Clear)))
          continue;
        const double x = (i + 0.5) * job.printer.pitch_x_mm;
        const bool dark = x < middle && depth >= depth_mm && depth < depth_mm + 0.1;
        label = uint8_t(dark ? black : white);
      }
    builder.add(slice);
  }
  const MaterialGrid medium = builder.finish();
  const Boundary boundary = Boundary(job.grid, profile.clear_coat_mm);
  SurfacePredictionOptions options;
  options.spp = 96;
  const SurfacePrediction prediction =
      predict_surface_samples(job.grid, medium, boundary, profile, options);

  // Average the top-face samples per voxel column across the edge, away from the box's rim.
  std::map<int, std::pair<double, int>> columns;
  for (size_t s = 0; s < job.grid.samples.size(); ++s) {
    const SurfaceSample& sample = job.grid.samples[s];
    if (sample.normal.z < 0.99f || sample.position.y < coat + 0.3 || sample.position.y > coat + 0.9)
      continue;
    auto& column = columns[sample.voxel.x()];
    column.first += prediction.mean[s].y;
    ++column.second;
  }
  EdgeProfile edge;
  for (const auto& [i, sum] : columns) {
    edge.x.push_back(i * job.grid.voxel_mm - middle);
    edge.luminance.push_back(sum.first / sum.second);
  }
  return edge;
}

// 10-90 % width of the rise from the dark plateau (x < -0.6 mm) to the white one (x > 0.6 mm).
double edge_width(const EdgeProfile& edge) {
  double dark = 0, light = 0;
  int n_dark = 0, n_light = 0;
  for (size_t i = 0; i < edge.x.size(); ++i) {
    if (edge.x[i] < -0.9 && edge.x[i] > -1.3) dark += edge.luminance[i], ++n_dark;
    if (edge.x[i] > 0.9 && edge.x[i] < 1.3) light += edge.luminance[i], ++n_light;
  }
  dark /= n_dark;
  light /= n_light;
  auto crossing = [&](double level) {
    const double target = dark + level * (light - dark);
    for (size_t i = 1; i < edge.x.size(); ++i)
      if (edge.luminance[i - 1] < target && edge.luminance[i] >= target) {
        const double t =
            (target - edge.luminance[i - 1]) / (edge.luminance[i] - edge.luminance[i - 1]);
        return edge.x[i - 1] + t * (edge.x[i] - edge.x[i - 1]);
      }
    return 0.0;
  };
  EXPECT_LT(dark, light - 0.1) << "the black must show as a darker plateau";
  return crossing(0.9) - crossing(0.1);
}

// Widths measured here: 0.55 mm with the black at the surface and 0.83 mm with it
// 0.3 mm deep. The assertion asks for 1.3x, a margin well beyond the noise of 96 paths per
// sample averaged over ~7 samples per column.
TEST(EdgeBlur, EdgeWidthShrinksAsTheBlackMovesTowardTheSurface) {
  const double shallow = edge_width(predict_edge(0.0));
  const double deep = edge_width(predict_edge(0.3));
  std::printf("edge 10-90%% width: black at the surface %.3f mm, 0.3 mm deep %.3f mm\n", shallow,
              deep);
  EXPECT_GT(shallow, 0.0);
  EXPECT_GT(deep, 1.3 * shallow);
}

}  // namespace
}  // namespace unscatter
