// The driver ABI end to end: the C host, the GCVF zip recounted against its XML, driver
// discovery, overriding and refusal of a mismatched ABI.
#include <gtest/gtest.h>
#include <zip.h>

#include <fstream>
#include <map>
#include <regex>

#include "formats/png_image.h"
#include "tests/test_support.h"

namespace unscatter {
namespace {

namespace fs = std::filesystem;

fs::path make_demo_model(const fs::path& folder) {
  std::string log;
  EXPECT_EQ(testing::run_unscatter("demo-model --out '" + folder.string() + "'", &log), 0) << log;
  return folder / "demo.obj";
}

int run(const std::string& command, std::string* output) {
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return -1;
  char buffer[4096];
  size_t n;
  output->clear();
  while ((n = fread(buffer, 1, sizeof buffer, pipe)) > 0) output->append(buffer, n);
  const int status = pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string xml_value(const std::string& xml, const std::string& tag) {
  std::smatch m;
  if (!std::regex_search(xml, m, std::regex("<" + tag + ">([^<]*)</" + tag + ">"))) return {};
  return m[1];
}

// Reads every entry of a zip into memory.
std::map<std::string, std::string> read_zip(const fs::path& path) {
  std::map<std::string, std::string> entries;
  int error = 0;
  zip_t* archive = zip_open(path.c_str(), ZIP_RDONLY, &error);
  if (!archive) return entries;
  for (zip_int64_t i = 0; i < zip_get_num_entries(archive, 0); ++i) {
    zip_stat_t st;
    zip_stat_index(archive, zip_uint64_t(i), 0, &st);
    zip_file_t* file = zip_fopen_index(archive, zip_uint64_t(i), 0);
    std::string data(st.size, '\0');
    zip_fread(file, data.data(), st.size);
    zip_fclose(file);
    entries[st.name] = data;
  }
  zip_close(archive);
  return entries;
}

TEST(DriverAbi, CHostExportsBothFormatsAndCancelsCleanly) {
  testing::TempDir dir;
  const fs::path model = make_demo_model(dir.path / "model");
  const fs::path out = dir.path / "out";
  fs::create_directories(out);
  std::string log;
  const int rc = run(std::string("'") + UNSCATTER_C_HOST + "' '" + UNSCATTER_J750_DRIVER +
                         "' j750 '" + model.string() + "' '" + out.string() + "'",
                     &log);
  ASSERT_EQ(rc, 0) << log;
  EXPECT_NE(log.find("format gcvf"), std::string::npos) << log;
  EXPECT_TRUE(fs::exists(out / "voxelprint" / "job.json"));
  EXPECT_TRUE(fs::exists(out / "voxelprint" / "slices" / "demo_0001.png"));
  EXPECT_TRUE(fs::exists(out / "gcvf" / "demo.gcvf"));
  EXPECT_FALSE(fs::exists(out / "gcvf" / ".gcvf-layers"));
  EXPECT_FALSE(fs::exists(out / "cancelled"));
  EXPECT_FALSE(fs::exists(out / "cancelled.partial"));

  // The GCVF: layer_0.png ... layer_{N-1}.png plus ConfigFile.xml whose numbers match the PNGs,
  // and the same pixels as the Voxel Print stack.
  const auto entries = read_zip(out / "gcvf" / "demo.gcvf");
  ASSERT_TRUE(entries.count("ConfigFile.xml"));
  const std::string xml = entries.at("ConfigFile.xml");
  EXPECT_EQ(xml_value(xml, "Version"), "2");
  EXPECT_EQ(xml_value(xml, "XDpi"), "600");
  EXPECT_EQ(xml_value(xml, "YDpi"), "300");
  EXPECT_EQ(xml_value(xml, "SliceThicknessNanoMeter"), "27000");
  EXPECT_EQ(xml_value(xml, "ImageFilePrefix"), "layer_");
  EXPECT_EQ(xml_value(xml, "BackGroundMaterialRGBA"), "0 0 0 255");
  const int slices = std::stoi(xml_value(xml, "NumberOfSlices"));
  const int width = std::stoi(xml_value(xml, "SliceWidth"));
  const int height = std::stoi(xml_value(xml, "SliceHeight"));
  EXPECT_EQ(entries.size(), size_t(slices) + 1);
  std::map<std::string, long long> counted;  // "R G B" -> voxels
  for (int k = 0; k < slices; ++k) {
    const std::string name = "layer_" + std::to_string(k) + ".png";
    ASSERT_TRUE(entries.count(name)) << name;
    const fs::path extracted = dir.path / "layer.png";
    std::ofstream(extracted, std::ios::binary) << entries.at(name);
    const RgbImage image = read_png(extracted);
    ASSERT_EQ(image.width, width);
    ASSERT_EQ(image.height, height);
    char stack_name[64];
    std::snprintf(stack_name, sizeof stack_name, "demo_%04d.png", k + 1);
    ASSERT_EQ(read_png(out / "voxelprint" / "slices" / stack_name).pixels, image.pixels) << name;
    for (size_t p = 0; p < image.pixels.size(); p += 3) {
      if (!image.pixels[p] && !image.pixels[p + 1] && !image.pixels[p + 2]) continue;
      ++counted[std::to_string(image.pixels[p]) + " " + std::to_string(image.pixels[p + 1]) + " " +
                std::to_string(image.pixels[p + 2])];
    }
  }
  const std::regex material(
      "<Material>\\s*<Name>([^<]*)</Name>\\s*<RGBA>(\\d+ \\d+ \\d+) 255</RGBA>\\s*"
      "<VoxelCount>(\\d+)</VoxelCount>");
  int materials = 0;
  long long total = 0;
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), material);
       it != std::sregex_iterator(); ++it) {
    ++materials;
    const long long declared = std::stoll((*it)[3]);
    EXPECT_EQ(declared, counted[(*it)[2]]) << (*it)[1];
    total += declared;
  }
  EXPECT_EQ(materials, 6);
  long long all = 0;
  for (const auto& [rgb, n] : counted) all += n;
  EXPECT_EQ(total, all);
}

TEST(DriverAbi, HostListsDriversAndFormats) {
  std::string log;
  ASSERT_EQ(testing::run_unscatter("drivers", &log), 0) << log;
  EXPECT_NE(log.find("j750"), std::string::npos) << log;
  ASSERT_EQ(testing::run_unscatter("formats", &log), 0) << log;
  EXPECT_NE(log.find("voxelprint"), std::string::npos) << log;
  EXPECT_NE(log.find("gcvf"), std::string::npos) << log;
}

// The host's own usage: --help and --version succeed; a misspelt command or a bad option value
// is bad input like any other (status 1, one "unscatter: error:" line naming it).
TEST(DriverAbi, HostUsageErrorsSayWhatIsWrong) {
  std::string log;
  EXPECT_EQ(testing::run_unscatter("--help", &log), 0) << log;
  EXPECT_EQ(testing::run_unscatter("--version", &log), 0) << log;
  EXPECT_EQ(log.rfind("unscatter ", 0), 0u) << log;
  EXPECT_EQ(testing::run_unscatter("prnt model.glb", &log), 1) << log;
  EXPECT_EQ(log.rfind("unscatter: error: no command 'prnt'", 0), 0u) << log;
  EXPECT_EQ(testing::run_unscatter("print model.glb --out out --ca 200", &log), 1) << log;
  EXPECT_EQ(log.rfind("unscatter: error: --ca: must be in (0, 100]", 0), 0u) << log;
}

TEST(DriverAbi, MismatchedDriverIsRefusedWithAMessage) {
  std::string log;
  testing::run_unscatter(std::string("drivers --driver-path '") + UNSCATTER_BAD_DRIVER_DIR + "'",
                         &log);
  EXPECT_NE(log.find("ABI version"), std::string::npos) << log;
  EXPECT_NE(log.find("refusing"), std::string::npos) << log;
  EXPECT_NE(log.find("j750"), std::string::npos) << "the good driver is still listed: " << log;
}

TEST(DriverAbi, LaterDriverOfTheSameNameOverridesEarlierOne) {
  testing::TempDir dir;
  fs::copy_file(UNSCATTER_J750_DRIVER, dir.path / "libunscatter-j750-copy.so");
  std::string log;
  ASSERT_EQ(testing::run_unscatter("drivers --driver-path '" + dir.path.string() + "'", &log), 0)
      << log;
  EXPECT_NE(log.find(dir.path.string()), std::string::npos) << log;
  EXPECT_EQ(log.find(UNSCATTER_J750_DRIVER), std::string::npos) << log;
}

TEST(DriverAbi, PrintThroughTheHostWritesGcvf) {
  testing::TempDir dir;
  const fs::path model = make_demo_model(dir.path / "model");
  std::string log;
  ASSERT_EQ(testing::run_unscatter(
                "print '" + model.string() +
                    "' --up z --size-mm 6 --mode direct --format gcvf --quiet --out '" +
                    (dir.path / "job").string() + "'",
                &log),
            0)
      << log;
  EXPECT_TRUE(fs::exists(dir.path / "job" / "demo.gcvf"));
  EXPECT_TRUE(fs::exists(dir.path / "job" / "job.json"));
  EXPECT_FALSE(fs::exists(dir.path / "job" / "slices"));
}

TEST(DriverAbi, CtrlCCancelsTheJobSaysTheStageAndLeavesNothing) {
  UNSCATTER_SHARED_DATA(data);
  testing::TempDir dir;
  const fs::path out = dir.path / "job";
  std::string log;
  // SIGINT after 3 s of a job that takes longer; --preserve-status returns the host's own exit.
  const int rc = run(std::string("timeout --preserve-status -s INT 3 '") + UNSCATTER_BINARY +
                         "' print '" + (data / "meshes/duck/Duck.glb").string() +
                         "' --size-mm 60 --threads 1 --out '" + out.string() + "'",
                     &log);
  EXPECT_EQ(rc, 130) << log;
  EXPECT_NE(log.find("cancelled"), std::string::npos) << log;
  EXPECT_NE(log.find("stage '"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(fs::path(out.string() + ".partial")));
}

}  // namespace
}  // namespace unscatter
