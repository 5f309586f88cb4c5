#include "driver/slab_report.h"

#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/common/error.h"

namespace unscatter {
namespace {

TEST(SlabReport, LightNames) {
  EXPECT_EQ(parse_slab_light("all"), SlabLight::All);
  EXPECT_EQ(parse_slab_light("top"), SlabLight::Top);
  EXPECT_THROW(parse_slab_light("bottom"), Error);
}

TEST(SlabReport, SpecFromArguments) {
  SlabCommandArgs args;
  EXPECT_THROW(slab_spec_from_args(args), Error);  // neither form
  args.albedo = "0.9";
  EXPECT_THROW(slab_spec_from_args(args), Error);  // incomplete homogeneous form
  args.sigma_t = "6,9,24";
  args.thickness_mm = 2.0;
  args.coat_mm = 0.12;
  args.light = "top";
  args.ior = 1.4;
  const SlabSpec spec = slab_spec_from_args(args);
  EXPECT_EQ(spec.channels(), 3);
  EXPECT_EQ(spec.light, SlabLight::Top);
  EXPECT_DOUBLE_EQ(spec.index_of_refraction, 1.4);
  EXPECT_DOUBLE_EQ(spec.coat_top_mm, 0.12);
  EXPECT_DOUBLE_EQ(spec.coat_bottom_mm, 0.12);
  EXPECT_NEAR(spec.thickness_mm(), 2.24, 1e-12);
  args.layers = {"0.5:6:1"};
  EXPECT_THROW(slab_spec_from_args(args), Error);  // both forms
  SlabCommandArgs layered;
  layered.layers = {"0.99947:6,9,24:0.2", "0.5:24:0.1:0"};
  layered.g = "0.3";
  const SlabSpec two = slab_spec_from_args(layered);
  ASSERT_EQ(two.layers.size(), 2u);
  EXPECT_EQ(two.layers[0].g, std::vector<double>{0.3});
  EXPECT_EQ(two.layers[1].g, std::vector<double>{0.0});
  layered.layers = {"0.9,0.8:6,9,24:0.2"};  // 2 albedos for 3 channels
  EXPECT_THROW(slab_spec_from_args(layered), Error);
}

TEST(SlabReport, JsonOutput) {
  SlabCommandArgs args;
  args.albedo = "0.9,0.5,0.2";
  args.sigma_t = "6,9,24";
  args.thickness_mm = 1.0;
  args.spp = 1024;
  args.json = true;
  std::ostringstream out;
  EXPECT_EQ(run_slab_command(args, out), 0);
  const nlohmann::json j = nlohmann::json::parse(out.str());
  for (const char* key :
       {"reflectance", "reflectance_stderr", "transmittance", "transmittance_stderr"}) {
    ASSERT_TRUE(j.contains(key)) << key;
    ASSERT_EQ(j[key].size(), 3u) << key;
  }
  EXPECT_EQ(j["spp"].get<int>(), 1024);
  EXPECT_GE(j["seconds"].get<double>(), 0.0);
  EXPECT_EQ(j["light"], "all");
  // Darker channels reflect less.
  EXPECT_GT(j["reflectance"][0].get<double>(), j["reflectance"][1].get<double>());
  EXPECT_GT(j["reflectance"][1].get<double>(), j["reflectance"][2].get<double>());
  // The same run twice prints the same numbers (seconds aside).
  std::ostringstream again;
  run_slab_command(args, again);
  nlohmann::json k = nlohmann::json::parse(again.str());
  EXPECT_EQ(j["reflectance"], k["reflectance"]);
  EXPECT_EQ(j["transmittance_stderr"], k["transmittance_stderr"]);

  args.json = false;
  std::ostringstream text;
  run_slab_command(args, text);
  EXPECT_NE(text.str().find("reflectance"), std::string::npos);
}

}  // namespace
}  // namespace unscatter
