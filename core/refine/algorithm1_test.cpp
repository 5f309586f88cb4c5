// Algorithm 1 (§5.5, DESIGN section 4 "Refine") on hand-made iso-layers, every value worked out
// by hand in the comments: lightening travels inside-out and is compressed only below 0.25 mm,
// darkening travels outside-in scaled by c_a, and the result does not depend on visiting order.
#include "core/refine/algorithm1.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>

namespace unscatter {
namespace {

// One voxel per layer, all belonging to sample 0, layers 0.1 mm apart.
Correspondences column(int layers) {
  Correspondences k;
  k.layer_mm = 0.1;
  k.layer_begin.push_back(0);
  for (int z = 0; z < layers; ++z) {
    k.voxel.push_back(openvdb::Coord(0, 0, -z));
    k.nearest.push_back(0);
    k.depth_mm.push_back(float(0.1 * z));
    k.layer_begin.push_back(size_t(z + 1));
  }
  return k;
}

void expect_values(const SolutionValues& values, const std::vector<float>& red) {
  ASSERT_EQ(values.size(), red.size());
  for (size_t i = 0; i < red.size(); ++i) EXPECT_NEAR(values[i].x, red[i], 1e-6f) << "voxel " << i;
}

TEST(Algorithm1, LighteningPassesThroughWhiteAndCompressesOnlyBelowAQuarterMillimetre) {
  const Correspondences k = column(4);
  // Layers 0..3 at 0, 0.1, 0.2, 0.3 mm; only layer 3 is >= 0.25 mm deep.
  SolutionValues values = {glm::vec3(0.2f), glm::vec3(0.5f), glm::vec3(1.0f), glm::vec3(1.0f)};
  // D = +0.3. Layer 3: 1 + 0.3 = 1.3, compressed: 0.3 travels on, v = 1. Layer 2 (0.2 mm, no
  // compression): v = 1.3 -> 1, all 0.3 travels on. Layer 1: 0.8. Layer 0: 0.5. Darken: D- = 0.
  refine_solution(k, {glm::dvec3(0.3)}, RefineParameters{}, values);
  expect_values(values, {0.5f, 0.8f, 1.0f, 1.0f});
}

TEST(Algorithm1, CompressionStopsAtAnAbsorbingVoxelDeepInside) {
  const Correspondences k = column(4);
  SolutionValues values = {glm::vec3(0.2f), glm::vec3(0.5f), glm::vec3(1.0f), glm::vec3(0.6f)};
  // Layer 3 (0.3 mm): 0.6 + 0.3 = 0.9, takes it all: clamp(0.9 - 1, 0, 1) = 0 travels on.
  refine_solution(k, {glm::dvec3(0.3)}, RefineParameters{}, values);
  expect_values(values, {0.2f, 0.5f, 1.0f, 0.9f});
}

TEST(Algorithm1, DarkeningTakesAShareAndSendsWhatItCannotTakeDeeper) {
  const Correspondences k = column(4);
  SolutionValues values = {glm::vec3(0.1f), glm::vec3(0.5f), glm::vec3(1.0f), glm::vec3(1.0f)};
  // D = -0.4, c_p = 0.5, c_a = 4. Layer 0: 0.1 - 0.2 = -0.1 -> 0, sends clamp(4 * -0.1) = -0.4.
  // Layer 1: 0.5 - 0.2 = 0.3, sends clamp(4 * 0.3, -2, 0) = 0. Layers 2, 3 unchanged.
  refine_solution(k, {glm::dvec3(-0.4)}, RefineParameters{}, values);
  expect_values(values, {0.0f, 0.3f, 1.0f, 1.0f});
}

TEST(Algorithm1, ALayerPassesOnTheMeanOverItsVoxelsWhateverTheirOrder) {
  // Layer 0 has two voxels of sample 0 (0.1 and 0.5), layer 1 one (white).
  Correspondences k;
  k.layer_mm = 0.1;
  k.voxel = {openvdb::Coord(0, 0, 0), openvdb::Coord(1, 0, 0), openvdb::Coord(0, 0, -1)};
  k.nearest = {0, 0, 0};
  k.depth_mm = {0.0f, 0.0f, 0.1f};
  k.layer_begin = {0, 2, 3};
  // D = -0.4: voxel a: 0.1 - 0.2 = -0.1, sends -0.4; voxel b: 0.3, sends 0; mean -0.2.
  // Layer 1: 1 + 0.5 * -0.2 = 0.9.
  SolutionValues values = {glm::vec3(0.1f), glm::vec3(0.5f), glm::vec3(1.0f)};
  refine_solution(k, {glm::dvec3(-0.4)}, RefineParameters{}, values);
  expect_values(values, {0.0f, 0.3f, 0.9f});

  std::swap(k.voxel[0], k.voxel[1]);
  SolutionValues swapped = {glm::vec3(0.5f), glm::vec3(0.1f), glm::vec3(1.0f)};
  refine_solution(k, {glm::dvec3(-0.4)}, RefineParameters{}, swapped);
  expect_values(swapped, {0.3f, 0.0f, 0.9f});
}

TEST(Algorithm1, AVoxelStandingInForASampleDarkensByTheMeanAndPassesOnForBoth) {
  // Layer 0: a (sample 0), b (sample 1); layer 1: c (sample 0 only, standing in for sample 1);
  // layer 2: d (sample 1), e (sample 0).
  Correspondences k;
  k.layer_mm = 0.1;
  k.voxel = {openvdb::Coord(0, 0, 0), openvdb::Coord(1, 0, 0), openvdb::Coord(0, 0, -1),
             openvdb::Coord(1, 0, -2), openvdb::Coord(0, 0, -2)};
  k.nearest = {0, 1, 0, 1, 0};
  k.depth_mm = {0.0f, 0.0f, 0.1f, 0.2f, 0.2f};
  k.layer_begin = {0, 2, 3, 5};
  LayerStandIns stand_ins;
  stand_ins.layer_begin = {0, 0, 1, 1};
  stand_ins.sample = {1};
  stand_ins.voxel = {2};
  const std::vector<glm::dvec3> residual = {glm::dvec3(-0.4), glm::dvec3(-0.8)};
  const SolutionValues start = {glm::vec3(0.1f), glm::vec3(0.1f), glm::vec3(0.2f), glm::vec3(1.0f),
                                glm::vec3(1.0f)};
  // Layer 0: a 0.1 - 0.2 -> 0, sends -0.4; b 0.1 - 0.4 -> 0, sends -1.2. Layer 1: c takes the
  // mean of -0.4 and -1.2: 0.2 + 0.5 * -0.8 = -0.2 -> 0, and sends -0.8 on for both samples.
  // Layer 2: d and e 1 - 0.4 = 0.6.
  SolutionValues values = start;
  refine_solution(k, residual, RefineParameters{}, values, &stand_ins);
  expect_values(values, {0.0f, 0.0f, 0.0f, 0.6f, 0.6f});
  // Without it sample 1 skips layer 1: c 0.2 - 0.2 = 0 sends 0, and d takes -1.2: 0.4.
  values = start;
  refine_solution(k, residual, RefineParameters{}, values);
  expect_values(values, {0.0f, 0.0f, 0.0f, 0.4f, 1.0f});
}

// A 0.5 mm wall, one voxel per side and layer (0, 0.1, 0.2 mm below each face): sample 0 is the
// front, 1 the back; each voxel's further correspondence is the other face's sample, at the
// wall's thickness less its depth.
Correspondences two_sided_wall() {
  Correspondences k;
  k.layer_mm = 0.1;
  k.layer_begin = {0, 2, 4, 6};
  for (int z = 0; z < 3; ++z)
    for (int side = 0; side < 2; ++side) {
      k.voxel.push_back(openvdb::Coord(0, 0, side == 0 ? -z : z - 5));
      k.nearest.push_back(side);
      k.depth_mm.push_back(float(0.1 * z));
      std::array<int32_t, Correspondences::kFurther> further;
      std::array<float, Correspondences::kFurther> further_mm;
      further.fill(-1);
      further_mm.fill(0.0f);
      further[0] = 1 - side;
      further_mm[0] = float(0.5 - 0.1 * z);
      k.further.push_back(further);
      k.further_mm.push_back(further_mm);
    }
  return k;
}

// Voxel order of two_sided_wall(): front 0, back 0, front 0.1, back 0.1, front 0.2, back 0.2.
SolutionValues white_front_dark_back() {
  return {glm::vec3(1.0f), glm::vec3(0.2f), glm::vec3(1.0f),
          glm::vec3(0.2f), glm::vec3(1.0f), glm::vec3(1.0f)};
}

TEST(Algorithm1, SecondaryPassGivesTheOtherSideWhatTheWhiteFaceCouldNotTake) {
  const Correspondences k = two_sided_wall();
  SolutionValues values = white_front_dark_back();
  RefineParameters paper;
  paper.negotiation_length_mm = 0.0;
  // Front D = +0.3, its voxels white and all within 0.25 mm: nothing taken, the whole 0.3 left.
  // Secondary pass from the deepest layer: back 0.2 mm (0.3 mm from the front sample, so
  // compressed): 1.3 -> 1, 0.3 travels on; back 0.1 mm: 0.2 + 0.3 = 0.5, takes it all.
  refine_solution(k, {glm::dvec3(0.3), glm::dvec3(0.0)}, paper, values);
  expect_values(values, {1.0f, 0.2f, 1.0f, 0.5f, 1.0f, 1.0f});
}

TEST(Algorithm1, SecondaryPassSharesTheResidualByTheInfluenceAcrossTheWall) {
  const Correspondences k = two_sided_wall();
  SolutionValues values = white_front_dark_back();
  const RefineParameters parameters;  // negotiation length 0.65 mm
  EXPECT_DOUBLE_EQ(negotiation_influence(parameters, 0.4), std::exp(-0.4 / 0.65));
  // Back 0.2 mm: full, takes nothing, all 0.3 travels on. Back 0.1 mm, 0.4 mm from the front
  // sample: takes exp(-0.4 / 0.65) * 0.3 = 0.16212 -> 0.36212, and that settles the residual
  // (0.16212 / 0.54041 = 0.3): nothing reaches the back's surface voxel.
  refine_solution(k, {glm::dvec3(0.3), glm::dvec3(0.0)}, parameters, values);
  expect_values(values, {1.0f, 0.2f, 1.0f, 0.2f + 0.3f * float(std::exp(-0.4 / 0.65)), 1.0f, 1.0f});
  // 2.5 mm away a voxel takes 2 % of the residual.
  EXPECT_NEAR(negotiation_influence(parameters, 2.5), 0.0214, 1e-4);
}

TEST(Algorithm1, ChannelsAreIndependentAndValuesStayInTheUnitInterval) {
  const Correspondences k = column(3);
  SolutionValues values(3, glm::vec3(0.5f, 0.5f, 0.5f));
  // Red lightened by 2 (clamped to 1 everywhere it lands), green darkened by 2, blue untouched.
  refine_solution(k, {glm::dvec3(2.0, -2.0, 0.0)}, RefineParameters{}, values);
  for (const glm::vec3& v : values) {
    EXPECT_GE(v.x, 0.0f);
    EXPECT_LE(v.x, 1.0f);
    EXPECT_GE(v.y, 0.0f);
    EXPECT_FLOAT_EQ(v.z, 0.5f);
  }
  EXPECT_FLOAT_EQ(values[0].x, 1.0f);
  EXPECT_FLOAT_EQ(values[0].y, 0.0f);
}

}  // namespace
}  // namespace unscatter
