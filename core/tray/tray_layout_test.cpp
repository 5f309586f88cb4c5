// Automatic arrangement and the layout checks: parts never overlap or leave the tray, the
// arrangement does not depend on anything but the footprints, and errors name the parts.
#include "core/tray/tray_layout.h"

#include <gtest/gtest.h>

#include "core/common/error.h"
#include "tests/test_support.h"

namespace unscatter {
namespace {

// The Duck at 100 mm: 2,368 x 825 printer voxels (100.2 x 69.9 mm).
std::vector<TrayFootprint> ducks(int count) {
  std::vector<TrayFootprint> parts;
  for (int i = 0; i < count; ++i)
    parts.push_back({"Duck.glb (part " + std::to_string(i + 1) + ")", 2368, 825});
  return parts;
}

TEST(TrayLayout, TwelveDucksArrangeOnTheJ750TrayApartAndInside) {
  const PrinterProfile profile = testing::shipped_profile("j750");
  const auto parts = ducks(12);
  const auto offsets = arrange_on_tray(parts, profile, 5.0);
  ASSERT_EQ(offsets.size(), parts.size());
  EXPECT_NO_THROW(check_tray_layout(parts, offsets, profile));
  // Four 100 mm parts to a 490 mm shelf, 5 mm apart and from the edges: three shelves.
  EXPECT_EQ(offsets[0].x, int(std::ceil(5.0 / profile.pitch_x_mm() - 1e-6)));
  EXPECT_EQ(offsets[4].x, offsets[0].x);
  EXPECT_GT(offsets[4].y, offsets[0].y + 825);
  const TrayArea tray = tray_area(profile);
  EXPECT_EQ(tray.nx, 11574);  // 490 mm at 600 DPI
  EXPECT_EQ(tray.ny, 4606);   // 390 mm at 300 DPI
  // The gap holds between neighbours on a shelf and between shelves.
  const int gap_x = offsets[1].x - (offsets[0].x + 2368);
  EXPECT_GE(gap_x * profile.pitch_x_mm(), 5.0 - 1e-9);
  EXPECT_GE((offsets[4].y - (offsets[0].y + 825)) * profile.pitch_y_mm(), 5.0 - 1e-9);
  // Deterministic.
  EXPECT_EQ(arrange_on_tray(parts, profile, 5.0)[7].x, offsets[7].x);
}

TEST(TrayLayout, DeepestPartsGoFirstAndTooManyAreRefusedByName) {
  const PrinterProfile profile = testing::shipped_profile("j750");
  std::vector<TrayFootprint> parts = {{"small", 500, 200}, {"deep", 500, 900}};
  const auto offsets = arrange_on_tray(parts, profile, 2.0);
  EXPECT_LT(offsets[1].x, offsets[0].x);  // "deep" was placed first, at the shelf's start
  EXPECT_EQ(offsets[1].y, offsets[0].y);
  try {
    arrange_on_tray(ducks(30), profile, 5.0);
    FAIL() << "30 ducks fit on the tray";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("Duck.glb (part 21)"), std::string::npos) << e.what();
  }
}

TEST(TrayLayout, OverlapsAndPartsOffTheTrayAreErrorsNamingTheParts) {
  const PrinterProfile profile = testing::shipped_profile("j750");
  const std::vector<TrayFootprint> parts = {{"A.glb", 1000, 400}, {"B.obj", 1000, 400}};
  // Boxes that touch are apart; one voxel more is an overlap.
  EXPECT_NO_THROW(check_tray_layout(parts, {{0, 0}, {1000, 0}}, profile));
  try {
    check_tray_layout(parts, {{0, 0}, {999, 399}}, profile);
    FAIL() << "overlap accepted";
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("B.obj overlaps A.glb"), std::string::npos) << message;
  }
  try {
    check_tray_layout(parts, {{0, 0}, {11000, 0}}, profile);
    FAIL() << "a part off the tray accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("B.obj: leaves the tray"), std::string::npos);
  }
  EXPECT_THROW(check_tray_layout(parts, {{-1, 0}, {2000, 0}}, profile), InputError);
}

TEST(TrayLayout, TraySlicesReachTheFarthestPartAndTheTallest) {
  PrinterGrid a;
  a.nx = 100, a.ny = 50, a.nz = 40, a.object_slices = 35;
  PrinterGrid b = a;
  b.nx = 30, b.ny = 200, b.nz = 300, b.object_slices = 300;
  const PrinterGrid tray = tray_printer_grid({a, b}, {{10, 20}, {200, 5}});
  EXPECT_EQ(tray.nx, 230);
  EXPECT_EQ(tray.ny, 205);
  EXPECT_EQ(tray.nz, 300);
  EXPECT_EQ(tray.object_slices, 300);
}

}  // namespace
}  // namespace unscatter
