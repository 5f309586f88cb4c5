#include "core/predict/slab_layer_text.h"

#include <gtest/gtest.h>

#include "core/common/error.h"

namespace unscatter {
namespace {

TEST(SlabLayerText, ChannelValues) {
  EXPECT_EQ(parse_channel_values("0.5", "--albedo"), std::vector<double>{0.5});
  EXPECT_EQ(parse_channel_values("6,9,24", "--sigma-t"), (std::vector<double>{6, 9, 24}));
  EXPECT_EQ(parse_channel_values("+1e-3", "x"), std::vector<double>{1e-3});
  for (const char* bad : {"", "abc", "1,,2", "1,2,3,4", "0.5x", "1,", "nan", "inf", " 1"})
    EXPECT_THROW(parse_channel_values(bad, "--albedo"), Error) << bad;
}

TEST(SlabLayerText, LayerSyntax) {
  const SlabLayer a = parse_slab_layer("0.99947:6,9,24:1.0", {0.4});
  EXPECT_EQ(a.albedo, std::vector<double>{0.99947});
  EXPECT_EQ(a.sigma_t, (std::vector<double>{6, 9, 24}));
  EXPECT_DOUBLE_EQ(a.thickness_mm, 1.0);
  EXPECT_EQ(a.g, std::vector<double>{0.4});
  const SlabLayer b = parse_slab_layer("0.9,0.8,0.7:24:0.2:0.3,0.2,0.1", {0.4});
  EXPECT_EQ(b.g, (std::vector<double>{0.3, 0.2, 0.1}));
  for (const char* bad : {"0.5:6", "0.5:6:1:0.4:9", "0.5::1", "a:6:1", "0.5:6:1:"})
    EXPECT_THROW(parse_slab_layer(bad, {0.4}), Error) << bad;
}

}  // namespace
}  // namespace unscatter
