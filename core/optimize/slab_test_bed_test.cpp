#include "core/optimize/slab_test_bed.h"

#include <cmath>

#include <gtest/gtest.h>

#include "core/common/error.h"
#include "core/predict/slab.h"

namespace unscatter {
namespace {

// A two-sided 4 x 4 x 4 bed, thin enough (0.4 mm) that every voxel shows on a face; albedos
// vary per voxel and channel so that a gradient attributed to the wrong voxel shows.
SlabTestBed small_bed() {
  SlabTestBed bed;
  bed.roi = 4;
  bed.layers = 4;
  bed.thickness_mm = 0.4;
  bed.sides = TestBedSides::TwoSided;
  for (int i = 0; i < 16; ++i) {
    bed.front_target.push_back(glm::dvec3(0.2 + 0.04 * i, 0.5, 0.8 - 0.03 * i));
    bed.back_target.push_back(glm::dvec3(0.7, 0.3 + 0.02 * i, 0.4));
  }
  return bed;
}

AlbedoVolume varied_volume(const SlabTestBed& bed) {
  AlbedoVolume volume(size_t(bed.voxels()));
  for (size_t v = 0; v < volume.size(); ++v)
    volume[v] = glm::dvec3(0.75 + 0.2 * std::sin(1.3 * double(v)),
                           0.80 + 0.15 * std::cos(0.7 * double(v)), 0.9 - 0.004 * double(v));
  return volume;
}

// 1/2 sum over sensors of (appearance - target)^2, per channel.
glm::dvec3 half_squared_error(const SlabTestBed& bed, const TestBedPrediction& prediction) {
  const std::vector<glm::dvec3> targets = bed.targets();
  glm::dvec3 sum(0.0);
  for (size_t s = 0; s < targets.size(); ++s) {
    const glm::dvec3 r = prediction.appearance[s] - targets[s];
    sum += 0.5 * r * r;
  }
  return sum;
}

// The objective's gradient per channel and voxel from the Jacobian: sum_s r_s J[s][v].
std::vector<double> objective_gradient(const SlabTestBed& bed, const TestBedPrediction& p) {
  const std::vector<glm::dvec3> targets = bed.targets();
  const size_t voxels = size_t(bed.voxels());
  std::vector<double> g(3 * voxels, 0.0);
  for (int c = 0; c < 3; ++c)
    for (size_t s = 0; s < targets.size(); ++s) {
      const double r = p.appearance[s][c] - targets[s][c];
      for (size_t v = 0; v < voxels; ++v)
        g[size_t(c) * voxels + v] += r * p.jacobian[size_t(c)][s * voxels + v];
    }
  return g;
}

// Central differences of the objective with common random numbers (the same seed), every
// channel of voxel v moved at once (a channel's error depends on its own albedos only).
std::vector<double> finite_difference_gradient(const SlabTestBed& bed, const AlbedoVolume& volume,
                                               const TestBedOptions& options, double h) {
  TestBedOptions values = options;
  values.gradient = false;
  const size_t voxels = volume.size();
  std::vector<double> g(3 * voxels, 0.0);
  for (size_t v = 0; v < voxels; ++v) {
    AlbedoVolume up = volume, down = volume;
    up[v] += glm::dvec3(h);
    down[v] -= glm::dvec3(h);
    const glm::dvec3 difference = half_squared_error(bed, predict_test_bed(bed, up, values)) -
                                  half_squared_error(bed, predict_test_bed(bed, down, values));
    for (int c = 0; c < 3; ++c) g[size_t(c) * voxels + v] = difference[c] / (2.0 * h);
  }
  return g;
}

double relative_distance(const std::vector<double>& a, const std::vector<double>& b) {
  double difference = 0.0, norm = 0.0;
  for (size_t i = 0; i < a.size(); ++i) {
    difference += (a[i] - b[i]) * (a[i] - b[i]);
    norm += b[i] * b[i];
  }
  return std::sqrt(difference / norm);
}

TEST(SlabTestBed, GradientIsTheDerivativeOfTheSamePaths) {
  // Without roulette the prediction is smooth in the albedos for fixed random numbers, so the
  // path-replay gradient must equal the finite differences of the same estimator up to the
  // O(h^2) of central differences: a wrong voxel, a missed padding column or a wrong scale
  // shows at once.
  const SlabTestBed bed = small_bed();
  const AlbedoVolume volume = varied_volume(bed);
  TestBedOptions options;
  options.spp = 256;
  options.roulette_weight = 0.0;
  const std::vector<double> g = objective_gradient(bed, predict_test_bed(bed, volume, options));
  const std::vector<double> fd = finite_difference_gradient(bed, volume, options, 1e-4);
  EXPECT_LT(relative_distance(g, fd), 1e-3);
}

TEST(SlabTestBed, GradientMatchesFiniteDifferencesWithRoulette) {
  // The optimizer's setting: roulette on (at the bed's 0.05). Its decisions move with the
  // albedos, so the two estimates differ by noise: measured 0.017 at 4096 paths (0.14 with
  // roulette at 0.5, all of it the finite differences' flips). The bound is 0.05.
  const SlabTestBed bed = small_bed();
  const AlbedoVolume volume = varied_volume(bed);
  TestBedOptions options;
  options.spp = 2048;
  const std::vector<double> g = objective_gradient(bed, predict_test_bed(bed, volume, options));
  const std::vector<double> fd = finite_difference_gradient(bed, volume, options, 0.02);
  const double distance = relative_distance(g, fd);
  std::printf("||g_MC - g_FD|| / ||g_FD|| = %.4f\n", distance);
  EXPECT_LT(distance, 0.05);
}

TEST(SlabTestBed, UniformVolumeIsTheLayeredSlab) {
  // Every voxel of one albedo: the bed is a homogeneous layer over the white bulk, which
  // predict_slab computes independently (one sensor, no lateral structure).
  SlabTestBed bed;
  bed.roi = 2;
  bed.layers = 2;
  bed.thickness_mm = 3.0;
  bed.optimized_depth_mm = 0.3;
  bed.front_target.assign(4, glm::dvec3(0.5));
  const glm::dvec3 albedo(0.95, 0.99, 0.995);
  TestBedOptions options;
  options.spp = 16384;
  options.gradient = false;
  const TestBedPrediction p =
      predict_test_bed(bed, AlbedoVolume(size_t(bed.voxels()), albedo), options);
  SlabSpec spec;
  spec.layers.push_back({{albedo.x, albedo.y, albedo.z}, {6.0, 9.0, 24.0}, {0.4}, 0.3});
  spec.layers.push_back({{bed.bulk_albedo.x}, {6.0, 9.0, 24.0}, {0.4}, 2.7});
  SlabOptions slab_options;
  slab_options.spp = 65536;
  const SlabResult slab = predict_slab(spec, slab_options);
  for (int c = 0; c < 3; ++c) {
    double mean = 0.0, variance = 0.0;
    for (size_t s = 0; s < 4; ++s) {
      mean += p.appearance[s][c] / 4.0;
      variance += p.appearance_stderr[s][c] * p.appearance_stderr[s][c] / 16.0;
    }
    const double expected = slab.reflectance[size_t(c)] / bed.white_reflectance;
    const double sigma = std::sqrt(
        variance + std::pow(slab.reflectance_stderr[size_t(c)] / bed.white_reflectance, 2));
    EXPECT_NEAR(mean, expected, 4.0 * sigma) << "channel " << c;
  }
}

TEST(SlabTestBed, SameBytesWhateverTheThreads) {
  const SlabTestBed bed = small_bed();
  const AlbedoVolume volume = varied_volume(bed);
  TestBedOptions options;
  options.spp = 64;
  options.threads = 1;
  const TestBedPrediction one = predict_test_bed(bed, volume, options);
  options.threads = 2;
  const TestBedPrediction two = predict_test_bed(bed, volume, options);
  EXPECT_EQ(one.appearance, two.appearance);
  for (int c = 0; c < 3; ++c) EXPECT_EQ(one.jacobian[size_t(c)], two.jacobian[size_t(c)]);
}

TEST(SlabTestBed, BadInputIsNamed) {
  SlabTestBed bed = small_bed();
  EXPECT_THROW(predict_test_bed(bed, AlbedoVolume(3, glm::dvec3(0.5))), Error);
  AlbedoVolume volume(size_t(bed.voxels()), glm::dvec3(0.5));
  volume[5].y = 1.5;
  try {
    predict_test_bed(bed, volume);
    FAIL() << "an albedo of 1.5 was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("voxel 5"), std::string::npos) << e.what();
  }
  bed.back_target.pop_back();
  EXPECT_THROW(bed.validate(), Error);
}

}  // namespace
}  // namespace unscatter
