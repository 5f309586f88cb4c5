#include "core/halftone/error_diffusion.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

namespace unscatter {
namespace {

std::array<double, kMixingMaterials> mean_fractions(const std::vector<uint8_t>& chosen,
                                                    const std::vector<uint8_t>& region,
                                                    uint8_t which) {
  // A result of the wrong size or a region without pixels would make every mean NaN or
  // meaningless; say so instead of comparing those.
  EXPECT_EQ(chosen.size(), region.size());
  std::array<double, kMixingMaterials> mean{};
  size_t n = 0;
  for (size_t p = 0; p < std::min(chosen.size(), region.size()); ++p)
    if (region[p] == which) {
      mean[chosen[p]] += 1.0;
      ++n;
    }
  EXPECT_GT(n, 0u) << "no pixel of region " << int(which);
  for (double& m : mean) m /= double(n);
  return mean;
}

/// The choices of a `width`-pixel-wide slice as letters, rows separated by '|' ("YMC|KCM"), so
/// that a failure reads as materials, not bytes.
std::string letters(const std::vector<uint8_t>& chosen, size_t width) {
  std::string s;
  for (size_t p = 0; p < chosen.size(); ++p) {
    if (p > 0 && p % width == 0) s += '|';
    s += chosen[p] < kMixingMaterials ? "CMYKW"[chosen[p]] : '?';
  }
  return s;
}

/// Index of the first pixel where two results differ, -1 when they are equal (sizes included).
long first_difference(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b) {
  if (a.size() != b.size()) return 0;
  const auto d = std::mismatch(a.begin(), a.end(), b.begin());
  return d.first == a.end() ? -1 : long(d.first - a.begin());
}

/// What a reference run may change, so that a test can show it tells the real scheme from its
/// likely mistakes.
struct Scheme {
  std::array<int, 4> sixteenths{7, 3, 5, 1};  ///< ahead, below-behind, below, below-ahead
  bool serpentine = true;                     ///< odd rows right to left
  bool renormalize = true;       ///< shares divided by the weights of the neighbours that take
  bool regions_separate = true;  ///< only neighbours of the pixel's own region take error
};

// An implementation of the documented scheme written apart from diffuse_errors: one error
// buffer for the whole frame and an explicit step per row instead of two rolling rows. It uses
// float and makes every addition in the same order as the code under test (a pixel's carried
// error is summed in the order it is sent), so the two can be compared exactly rather than
// allowing for a choice that flips on a rounding.
std::vector<uint8_t> reference_diffuse(int width, int height, const std::vector<Cmykw>& desired,
                                       const std::vector<uint8_t>& region, const Scheme& scheme) {
  const auto at = [width](int x, int y) { return size_t(y) * size_t(width) + size_t(x); };
  std::vector<Cmykw> carried(desired.size(), Cmykw{});
  std::vector<uint8_t> chosen(desired.size(), 0);
  for (int y = 0; y < height; ++y) {
    const int step = scheme.serpentine && y % 2 == 1 ? -1 : 1;
    for (int n = 0, x = step > 0 ? 0 : width - 1; n < width; ++n, x += step) {
      const size_t p = at(x, y);
      const uint8_t own = region[p];
      if (own == 0) continue;
      Cmykw e;
      for (size_t m = 0; m < e.size(); ++m) e[m] = desired[p][m] + carried[p][m];
      // max_element returns the first of equal maxima: the lowest material index wins ties.
      const size_t pick = size_t(std::max_element(e.begin(), e.end()) - e.begin());
      chosen[p] = uint8_t(pick);
      e[pick] -= 1.0f;
      const int dx[4] = {step, -step, 0, step}, dy[4] = {0, 1, 1, 1};
      bool takes[4];
      float sum = 0.0f;
      for (int k = 0; k < 4; ++k) {
        const int nx = x + dx[k], ny = y + dy[k];
        const uint8_t r = nx >= 0 && nx < width && ny < height ? region[at(nx, ny)] : 0;
        takes[k] = r != 0 && (r == own || !scheme.regions_separate);
        if (takes[k]) sum += float(scheme.sixteenths[size_t(k)]) / 16.0f;
      }
      if (sum <= 0.0f) continue;  // no neighbour of its region: its error has nowhere to go
      for (int k = 0; k < 4; ++k) {
        if (!takes[k]) continue;
        const float weight = float(scheme.sixteenths[size_t(k)]) / 16.0f;
        const float share = scheme.renormalize ? weight / sum : weight;
        Cmykw& target = carried[at(x + dx[k], y + dy[k])];
        for (size_t m = 0; m < e.size(); ++m) target[m] += share * e[m];
      }
    }
  }
  return chosen;
}

// 3 x 2 pixels, one region, row-major (index = y * 3 + x).
const std::vector<Cmykw> kTinyDesired = {
    {0.0f, 0.0f, 0.7f, 0.2f, 0.1f},  // (0,0)
    {0.4f, 0.5f, 0.0f, 0.0f, 0.1f},  // (1,0)
    {0.3f, 0.6f, 0.1f, 0.0f, 0.0f},  // (2,0)
    {0.5f, 0.0f, 0.2f, 0.0f, 0.3f},  // (0,1)
    {0.4f, 0.4f, 0.0f, 0.2f, 0.0f},  // (1,1)
    {0.6f, 0.2f, 0.0f, 0.2f, 0.0f},  // (2,1)
};

// The result worked out by hand. Vectors are (C, M, Y, K, W), rounded to 4 decimals here; the
// smallest winning margin of any choice is 0.094 (at (2,0)), so neither that rounding nor
// float's (~1e-7) can flip one and the comparison is exact.
//
// Row 0, left to right.
// (0,0): value = desired = (0, 0, .7, .2, .1) -> Y. Error e = (0, 0, -.3, .2, .1).
//   In the image: ahead (1,0) 7, below (0,1) 5, below-ahead (1,1) 1; below-behind is outside,
//   so the shares are renormalized over 13/16: 7/13, 5/13, 1/13.
//   (1,0) += 7/13 e = (0, 0, -.1615, .1077, .0538)
//   (0,1) += 5/13 e = (0, 0, -.1154, .0769, .0385)
//   (1,1) += 1/13 e = (0, 0, -.0231, .0154, .0077)
// (1,0): (.4, .5, 0, 0, .1) + (0, 0, -.1615, .1077, .0538) = (.4, .5, -.1615, .1077, .1538)
//   -> M. e = (.4, -.5, -.1615, .1077, .1538), all four neighbours inside: 7, 3, 5, 1 /16.
//   (2,0) += 7/16 e = (.175, -.2188, -.0707, .0471, .0673)
//   (0,1) += 3/16 e = (.075, -.0938, -.0303, .0202, .0288)
//   (1,1) += 5/16 e = (.125, -.1562, -.0505, .0337, .0481)
//   (2,1) += 1/16 e = (.025, -.0312, -.0101, .0067, .0096)
// (2,0): (.3, .6, .1, 0, 0) + (.175, -.2188, -.0707, .0471, .0673)
//   = (.475, .3812, .0293, .0471, .0673) -> C. e = (-.525, .3812, .0293, .0471, .0673).
//   Only below-behind (1,1) 3 and below (2,1) 5 are inside: shares 3/8 and 5/8.
//   (1,1) += 3/8 e = (-.1969, .1430, .0110, .0177, .0252)
//   (2,1) += 5/8 e = (-.3281, .2383, .0183, .0294, .0421)
// Row 1, right to left (serpentine). It is the last row: only the pixel ahead (to the left)
// takes error, with the whole of it (7/16 renormalized over 7/16).
// (2,1): carried 1/16 of (1,0) + 5/8 of (2,0) = (-.3031, .2070, .0082, .0362, .0517);
//   (.6, .2, 0, .2, 0) + that = (.2969, .4070, .0082, .2362, .0517) -> M.
//   (1,1) += e = (.2969, -.5930, .0082, .2362, .0517)
// (1,1): carried 1/13 of (0,0) + 5/16 of (1,0) + 3/8 of (2,0) + all of (2,1)
//   = (.225, -.6062, -.0543, .3029, .1327);
//   (.4, .4, 0, .2, 0) + that = (.625, -.2062, -.0543, .5029, .1327) -> C.
//   (0,1) += e = (-.375, -.2062, -.0543, .5029, .1327)
// (0,1): carried 5/13 of (0,0) + 3/16 of (1,0) + all of (1,1) = (-.3, -.3, -.2, .6, .2). Check:
//   no error is lost inside one region, so this is the five pixels' desired sum
//   (1.7, 1.7, .8, .6, .2) less their choices Y + M + C + M + C = (2, 2, 1, 0, 0).
//   (.5, 0, .2, 0, .3) + that = (.2, -.3, 0, .6, .5) -> K. Its error has nowhere to go.
const std::string kTinyExpected = "YMC|KCM";

TEST(ErrorDiffusion, HandComputedThreeByTwoSlice) {
  const std::vector<uint8_t> region(6, 1);
  std::vector<uint8_t> chosen;
  diffuse_errors(3, 2, kTinyDesired, region, chosen);
  EXPECT_EQ(letters(chosen, 3), kTinyExpected);
}

// The same slice under the mistakes a review would look for. Each gives a different result
// (worked out the same way, first difference noted), so the hand-computed test above fails
// for each of them; the reference implementation must reproduce both the correct result and
// these, which checks the reference itself.
TEST(ErrorDiffusion, HandComputedSliceTellsTheSchemeFromItsMutations) {
  const std::vector<uint8_t> region(6, 1);
  EXPECT_EQ(letters(reference_diffuse(3, 2, kTinyDesired, region, Scheme{}), 3), kTinyExpected);

  struct Mutation {
    const char* what;
    Scheme scheme;
    std::string expected;
  };
  const Mutation mutations[] = {
      // (1,0) gets only 1/13 of (0,0)'s error and still picks M; (2,0) then gets 1/16 of
      // (1,0)'s: (.325, .5687, .0986, .001, .0067) -> M instead of C.
      {"7/16 and 1/16 swapped", Scheme{{1, 3, 5, 7}, true, true, true}, "YMM|KCC"},
      // Row 1 left to right: (0,1) comes first with 5/13 of (0,0) + 3/16 of (1,0):
      // (.575, -.0938, .0543, .0971, .3673) -> C instead of K.
      {"no serpentine", Scheme{{7, 3, 5, 1}, false, true, true}, "YMC|CWM"},
      // The border loses error: (2,0) passes only 3/16 and 5/16 of its error, and (2,1) sees
      // (.4609, .2879, .0051, .2174, .0286) -> C instead of M.
      {"no renormalization", Scheme{{7, 3, 5, 1}, true, false, true}, "YMC|CMC"},
      // (2,0) sends 5/8 below-behind and 3/8 below: (2,1) sees (.4281, .3117, ...) -> C.
      {"3/16 and 5/16 swapped", Scheme{{7, 5, 3, 1}, true, true, true}, "YMC|KMC"},
  };
  for (const Mutation& m : mutations) {
    const std::string got = letters(reference_diffuse(3, 2, kTinyDesired, region, m.scheme), 3);
    EXPECT_EQ(got, m.expected) << m.what;
    EXPECT_NE(got, kTinyExpected) << m.what << " is not told apart by the hand-computed slice";
  }
}

// Random mixtures (each summing to 1) in an empty frame, a ring (region 1) and a core
// (region 2) of the given centre and radii [pixels].
struct Ring {
  double cx, cy, outer, inner;
};
void ring_slice(int w, int h, Ring ring, unsigned seed, std::vector<Cmykw>& desired,
                std::vector<uint8_t>& region) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  desired.assign(size_t(w * h), Cmykw{});
  region.assign(size_t(w * h), 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t p = size_t(y * w + x);
      float sum = 0;
      for (auto& f : desired[p]) sum += (f = u(rng));
      for (auto& f : desired[p]) f /= sum;
      const double r = std::hypot(x - ring.cx, y - ring.cy);
      region[p] = r > ring.outer ? 0 : (r > ring.inner ? 1 : 2);
    }
}

// Beyond the tiny slice: the real code equals the reference on a random slice with fixed
// pixels and two regions, choice for choice; and on the same slice every mutation differs.
TEST(ErrorDiffusion, MatchesTheReferenceOnARandomSliceWithRegions) {
  const int w = 57, h = 38;  // odd width: a serpentine row ends on the other edge
  std::vector<Cmykw> desired;
  std::vector<uint8_t> region;
  ring_slice(w, h, {28.0, 19.0, 17.0, 12.0}, 11, desired, region);
  std::vector<uint8_t> chosen;
  diffuse_errors(w, h, desired, region, chosen);
  ASSERT_EQ(chosen.size(), desired.size());
  EXPECT_EQ(first_difference(chosen, reference_diffuse(w, h, desired, region, Scheme{})), -1)
      << "first pixel where the code and the reference differ";
  for (const Scheme& mutated :
       {Scheme{{1, 3, 5, 7}, true, true, true}, Scheme{{7, 3, 5, 1}, false, true, true},
        Scheme{{7, 3, 5, 1}, true, false, true}, Scheme{{7, 3, 5, 1}, true, true, false}})
    EXPECT_NE(first_difference(chosen, reference_diffuse(w, h, desired, region, mutated)), -1);
}

// Region 1 (one uniform mixture) and region 2 as a checkerboard of 3 x 2 blocks, so that every
// block of region 1 has region 2 ahead, behind and below it in both scan directions: region 1's
// choices must be the same whatever region 2 holds, and the same as with region 2 made fixed
// pixels.
TEST(ErrorDiffusion, NoErrorCrossesBetweenRegions) {
  const int w = 36, h = 24;
  const Cmykw shell{0.3f, 0.0f, 0.2f, 0.1f, 0.4f};
  std::vector<uint8_t> region(size_t(w * h));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) region[size_t(y * w + x)] = (x / 3 + y / 2) % 2 == 0 ? 1 : 2;
  std::vector<Cmykw> white(region.size()), noisy(region.size());
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (size_t p = 0; p < region.size(); ++p) {
    white[p] = region[p] == 1 ? shell : Cmykw{0, 0, 0, 0, 1};
    noisy[p] = shell;
    if (region[p] == 2) {
      float sum = 0;
      for (auto& f : noisy[p]) sum += (f = u(rng));
      for (auto& f : noisy[p]) f /= sum;
    }
  }
  std::vector<uint8_t> region_alone = region;
  for (auto& r : region_alone)
    if (r == 2) r = 0;

  std::vector<uint8_t> with_white, with_noise, alone;
  diffuse_errors(w, h, white, region, with_white);
  diffuse_errors(w, h, noisy, region, with_noise);
  diffuse_errors(w, h, noisy, region_alone, alone);
  ASSERT_EQ(with_white.size(), region.size());
  ASSERT_EQ(with_noise.size(), region.size());
  ASSERT_EQ(alone.size(), region.size());
  size_t region1 = 0, region2_differs = 0, changed_by_noise = 0, changed_when_alone = 0;
  for (size_t p = 0; p < region.size(); ++p) {
    if (region[p] == 2) {
      region2_differs += with_white[p] != with_noise[p];
      continue;
    }
    ++region1;
    changed_by_noise += with_white[p] != with_noise[p];
    changed_when_alone += with_white[p] != alone[p];
  }
  EXPECT_EQ(changed_by_noise, 0u) << "of " << region1 << " region-1 pixels";
  EXPECT_EQ(changed_when_alone, 0u) << "of " << region1 << " region-1 pixels";
  EXPECT_GT(region1, 400u);
  // Region 2's content did change: otherwise the comparison above would prove nothing.
  EXPECT_GT(region2_differs, 100u);

  // The test has the power to see a leak: with error flowing across regions (the reference,
  // mutated), region 1 does change with region 2's content.
  Scheme leaky;
  leaky.regions_separate = false;
  const auto leaky_white = reference_diffuse(w, h, white, region, leaky);
  const auto leaky_noise = reference_diffuse(w, h, noisy, region, leaky);
  size_t region1_changed = 0;
  for (size_t p = 0; p < region.size(); ++p)
    region1_changed += region[p] == 1 && leaky_white[p] != leaky_noise[p];
  EXPECT_GT(region1_changed, 20u);
}

// Plain and modulated: the modulation's noise is in the choices only, never in the error
// passed on, so the mean is kept as well.
TEST(ErrorDiffusion, UniformSliceKeepsItsMeanMixture) {
  const int w = 300, h = 200;
  const std::vector<Cmykw> mixtures = {{0.2f, 0.1f, 0.05f, 0.0f, 0.65f},
                                       {0.0f, 0.0f, 0.0f, 0.03f, 0.97f},
                                       {0.5f, 0.5f, 0.0f, 0.0f, 0.0f},
                                       {0.11f, 0.23f, 0.37f, 0.07f, 0.22f}};
  for (const ThresholdModulation modulation : {ThresholdModulation{}, ThresholdModulation{1, 11}})
    for (const Cmykw& mix : mixtures) {
      std::vector<Cmykw> desired(size_t(w * h), mix);
      std::vector<uint8_t> region(size_t(w * h), 1), chosen;
      diffuse_errors(w, h, desired, region, chosen, modulation);
      ASSERT_EQ(chosen.size(), desired.size());
      const auto mean = mean_fractions(chosen, region, 1);
      for (int m = 0; m < kMixingMaterials; ++m)
        EXPECT_NEAR(mean[size_t(m)], mix[size_t(m)], modulation.amplitude > 0 ? 0.002 : 0.01)
            << "material " << m << ", modulation " << modulation.amplitude;
    }
}

TEST(ErrorDiffusion, RegionsKeepTheirOwnMeanAndFixedPixelsStayOut) {
  // A ring of shell (region 1) around a white core (region 2), in an empty frame (region 0):
  // a thin shell must keep its mixture even though it touches the core.
  const int w = 240, h = 240;
  std::vector<Cmykw> desired(size_t(w * h), Cmykw{0, 0, 0, 0, 1});
  std::vector<uint8_t> region(size_t(w * h), 0), chosen;
  const Cmykw shell{0.3f, 0.0f, 0.2f, 0.1f, 0.4f};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double r = std::hypot(x - w / 2.0, y - h / 2.0);
      const size_t p = size_t(y * w + x);
      if (r < 100) region[p] = 2;
      if (r >= 100 && r < 103) {
        region[p] = 1;
        desired[p] = shell;
      }
    }
  diffuse_errors(w, h, desired, region, chosen);
  ASSERT_EQ(chosen.size(), desired.size());
  const auto mean = mean_fractions(chosen, region, 1);
  for (int m = 0; m < kMixingMaterials; ++m) EXPECT_NEAR(mean[size_t(m)], shell[size_t(m)], 0.02);
  const auto core = mean_fractions(chosen, region, 2);
  EXPECT_DOUBLE_EQ(core[4], 1.0);
}

TEST(ErrorDiffusion, EveryPixelGetsExactlyOneMaterialAndResultIsDeterministic) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  const int w = 64, h = 48;
  std::vector<Cmykw> desired(size_t(w * h));
  for (auto& d : desired) {
    float sum = 0;
    for (auto& f : d) sum += (f = u(rng));
    for (auto& f : d) f /= sum;
  }
  std::vector<uint8_t> region(size_t(w * h), 1), a, b;
  diffuse_errors(w, h, desired, region, a);
  diffuse_errors(w, h, desired, region, b);
  // One entry per pixel, checked first: the loop below would pass on an empty result.
  ASSERT_EQ(a.size(), size_t(w * h));
  EXPECT_EQ(a, b);
  for (uint8_t m : a) EXPECT_LT(m, kMixingMaterials);
}

// Each row's span from its first to its last region pixel (empty for a row without any).
std::vector<PixelSpan> tight_spans(int w, int h, const std::vector<uint8_t>& region) {
  std::vector<PixelSpan> spans(static_cast<size_t>(h));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (region[size_t(y * w + x)] == 0) continue;
      PixelSpan& s = spans[size_t(y)];
      if (s.begin >= s.end) s.begin = x;
      s.end = x + 1;
    }
  return spans;
}

// The span form visits only each row's region pixels: on a slice whose region is a ring and a
// core inside an empty frame (rows of different extents, some empty), with the tightest spans,
// it chooses exactly what the whole-row form chooses.
TEST(ErrorDiffusion, RowSpansChooseWhatWholeRowsChoose) {
  const int w = 61, h = 44;
  std::vector<Cmykw> desired;
  std::vector<uint8_t> region;
  ring_slice(w, h, {30.0, 20.0, 18.0, 11.0}, 23, desired, region);
  std::vector<PixelSpan> spans = tight_spans(w, h, region);
  ASSERT_EQ(spans[0].begin, spans[0].end) << "the test needs rows without region pixels";
  std::vector<uint8_t> whole;
  diffuse_errors(w, h, desired, region, whole);
  std::vector<uint8_t> by_span(desired.size(), 0);
  diffuse_errors(w, h, desired.data(), region.data(), spans.data(), by_span.data());
  EXPECT_EQ(first_difference(by_span, whole), -1) << "first pixel where the span form differs";
  // Spans that miss region pixels change the result: the test sees the spans.
  for (PixelSpan& s : spans)
    if (s.begin < s.end) ++s.begin;
  std::vector<uint8_t> clipped(desired.size(), 0);
  diffuse_errors(w, h, desired.data(), region.data(), spans.data(), clipped.data());
  EXPECT_NE(first_difference(clipped, whole), -1);
}

// Threshold modulation (ThresholdModulation) on a slice of the calibration's patch block
// (14 x 14 mm at 600 x 300 DPI): a tint's dots come at once and are spread over the slice.
// Without it the 0.1 % tint has its every dot in the last rows, the defect it mends.
TEST(ErrorDiffusion, ModulationStartsATintAtOnceAndSpreadsItOverTheSlice) {
  const int w = 331, h = 165;
  std::vector<uint8_t> region(size_t(w * h), 1);
  auto yellow_per_quarter = [&](float f, float amplitude) {
    const std::vector<Cmykw> desired(size_t(w * h), Cmykw{0, 0, f, 0, 1.0f - f});
    std::vector<uint8_t> chosen;
    diffuse_errors(w, h, desired, region, chosen, ThresholdModulation{amplitude, 3});
    std::array<double, 4> quarter{};
    for (size_t p = 0; p < chosen.size(); ++p)
      if (chosen[p] == 2) quarter[p / size_t(w) * 4 / size_t(h)] += 1.0;
    return quarter;
  };
  const auto plain = yellow_per_quarter(0.001f, 0.0f);
  EXPECT_EQ(plain[0] + plain[1] + plain[2], 0.0) << "the defect the modulation mends is gone?";
  for (float f : {0.001f, 0.003f, 0.01f, 0.03f}) {
    const auto q = yellow_per_quarter(f, 1.0f);
    const double expected = double(f) * w * h;
    std::printf("[ info ] f %.3f: %.0f %.0f %.0f %.0f dots per quarter, %.1f expected in all\n",
                double(f), q[0], q[1], q[2], q[3], expected);
    // The count: a modulated tint runs with more error in hand than a plain one (a dot waits
    // for its noise), and what the last rows hold never prints: about a dot per dot spacing
    // (1 / sqrt(f) pixels) along the slice, measured 5.6 of 54.6 dots at 0.1 %, 27 of 1638 at
    // 3 %. Never over by more than a few dots.
    const double count = q[0] + q[1] + q[2] + q[3];
    EXPECT_GE(count, expected - w * std::sqrt(double(f))) << "f " << f;
    EXPECT_LE(count, expected + 6.0) << "f " << f;
    // Every quarter of the slice has its share: within 60 % at 14 dots a quarter (Poisson
    // alone would allow about +-50 % at 3 sigma), within 20 % at 400.
    for (int i = 0; i < 4; ++i)
      EXPECT_NEAR(q[size_t(i)], expected / 4, 3.0 + (f < 0.005f ? 0.6 : 0.2) * expected / 4)
          << "f " << f << " quarter " << i;
  }
}

TEST(ErrorDiffusion, ModulationKeepsPureMixturesPure) {
  const int w = 300, h = 200;
  // A pure material stays pure at the largest amplitude: no noise below 1 outweighs it.
  for (int pure = 0; pure < kMixingMaterials; ++pure) {
    Cmykw one{};
    one[size_t(pure)] = 1.0f;
    std::vector<Cmykw> desired(size_t(w * h), one);
    std::vector<uint8_t> region(size_t(w * h), 1), chosen;
    diffuse_errors(w, h, desired, region, chosen, ThresholdModulation{1.0f, 5});
    ASSERT_EQ(chosen.size(), desired.size());
    EXPECT_EQ(size_t(std::count(chosen.begin(), chosen.end(), uint8_t(pure))), chosen.size());
  }
}

// The noise is a function of the key and the pixel: the same key gives the same choices, the
// span form the whole-row form's, and another key (the next slice) another pattern.
TEST(ErrorDiffusion, ModulationNoiseDependsOnKeyAndPixelOnly) {
  const int w = 61, h = 44;
  std::vector<Cmykw> desired;
  std::vector<uint8_t> region;
  ring_slice(w, h, {30.0, 20.0, 18.0, 11.0}, 23, desired, region);
  std::vector<PixelSpan> spans = tight_spans(w, h, region);
  const ThresholdModulation slice7{1.0f, 7}, slice8{1.0f, 8};
  std::vector<uint8_t> whole, again, plain;
  diffuse_errors(w, h, desired, region, whole, slice7);
  diffuse_errors(w, h, desired, region, again, slice7);
  diffuse_errors(w, h, desired, region, plain);
  EXPECT_EQ(first_difference(again, whole), -1);
  std::vector<uint8_t> by_span(desired.size(), 0);
  diffuse_errors(w, h, desired.data(), region.data(), spans.data(), by_span.data(), slice7);
  EXPECT_EQ(first_difference(by_span, whole), -1) << "first pixel where the span form differs";
  std::vector<uint8_t> next;
  diffuse_errors(w, h, desired, region, next, slice8);
  size_t differ_next = 0, differ_plain = 0, pixels = 0;
  for (size_t p = 0; p < region.size(); ++p) {
    if (region[p] == 0) continue;
    ++pixels;
    differ_next += next[p] != whole[p];
    differ_plain += plain[p] != whole[p];
  }
  EXPECT_GT(differ_next, pixels / 10);
  EXPECT_GT(differ_plain, pixels / 10);
}

}  // namespace
}  // namespace unscatter
