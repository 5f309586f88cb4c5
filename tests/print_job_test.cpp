// End-to-end direct-mode jobs through the `unscatter` binary, checked against the mesh itself.
#include <gtest/gtest.h>
#include <openvdb/tools/Interpolation.h>

#include <cstring>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "core/color/color.h"
#include "core/common/error.h"
#include "core/correspond/nearest_sample.h"
#include "core/job/job.h"
#include "core/voxelize/voxelize.h"
#include "formats/mesh_io.h"
#include "formats/png_image.h"
#include "formats/profile_json.h"
#include "tests/test_support.h"

namespace unscatter {
namespace {

namespace fs = std::filesystem;

PrinterProfile j750() {
  return testing::shipped_profile("j750");
}

// Runs a 30 mm direct job and checks every acceptance point of the foundation issue on it:
// slice count and size from the mesh's own bounds, label colours only, pHYs, and the material
// fractions of the outer 0.1 mm under regions of nearly uniform texture colour.
void check_direct_print(const fs::path& model, const std::string& extra_args) {
  testing::TempDir dir;
  const fs::path out = dir.path / "job";
  std::string log;
  const int rc = testing::run_unscatter("print '" + model.string() +
                                            "' --mode direct --size-mm 30 --profile j750 --out '" +
                                            out.string() + "' --quiet " + extra_args,
                                        &log);
  ASSERT_EQ(rc, 0) << log;
  ASSERT_TRUE(fs::exists(out / "job.json"));
  ASSERT_FALSE(fs::exists(fs::path(out.string() + ".partial")));
  const PrinterProfile profile = j750();

  // Independent expectation of the size: the model's bounds, scaled to 30 mm, up = y.
  Diagnostics diagnostics;
  Scene scene = load_mesh(model, diagnostics);
  const Bounds b = scene_bounds(scene);
  const glm::dvec3 size = b.size() * (30.0 / std::max({b.size().x, b.size().y, b.size().z}));
  const double footprint_x = size.x + 0.24, footprint_y = size.z + 0.24, height = size.y + 0.24;

  const auto files = testing::slice_files(out);
  const int expected_slices = std::max(30, int(std::ceil(height / 0.027)));
  EXPECT_NEAR(double(files.size()), expected_slices, 1.0);
  const RgbImage first = read_png(files.front());
  EXPECT_NEAR(first.width * 25.4 / 600.0, footprint_x, 25.4 / 600.0);
  EXPECT_NEAR(first.height * 25.4 / 300.0, footprint_y, 25.4 / 300.0);
  EXPECT_EQ(first.pixels_per_metre_x, 23622u);
  EXPECT_EQ(first.pixels_per_metre_y, 11811u);

  const nlohmann::json manifest = nlohmann::json::parse(std::ifstream(out / "job.json"));
  EXPECT_EQ(manifest["slice_count"].get<int>(), int(files.size()));

  // Re-run the same stages in-process for the distances and nearest samples (same inputs:
  // the same grid) to know which printer voxels lie in the outer 0.1 mm and under which sample.
  JobSettings settings = testing::direct_settings();
  settings.placement.size_mm = 30.0;
  JobState job = prepare_job(std::move(scene), profile, settings, null_interrupter(), diagnostics);
  ASSERT_EQ(job.printer.nz, int(files.size()));

  // Samples whose texture is nearly uniform around them (all samples within 4 voxels differ by
  // less than 0.03 in sRGB), grouped by colour.
  const auto& samples = job.grid.samples;
  openvdb::Int32Grid surface_index(-1);
  for (size_t s = 0; s < samples.size(); ++s)
    surface_index.tree().setValue(samples[s].voxel, int(s));
  openvdb::Int32Grid::ConstAccessor surface_at(surface_index.tree());
  std::vector<int> group(samples.size(), -1);
  std::map<std::tuple<int, int, int>, int> group_of_colour;
  for (size_t s = 0; s < samples.size(); ++s) {
    const glm::dvec3 c = linear_to_srgb(glm::dvec3(samples[s].target));
    bool uniform = true;
    const auto v = samples[s].voxel;
    for (int dz = -4; dz <= 4 && uniform; ++dz)
      for (int dy = -4; dy <= 4 && uniform; ++dy)
        for (int dx = -4; dx <= 4 && uniform; ++dx) {
          const int other = surface_at.getValue(v.offsetBy(dx, dy, dz));
          if (other < 0) continue;
          const glm::dvec3 d = linear_to_srgb(glm::dvec3(samples[size_t(other)].target)) - c;
          uniform = std::max({std::abs(d.x), std::abs(d.y), std::abs(d.z)}) < 0.03;
        }
    if (!uniform) continue;
    const auto key = std::make_tuple(int(c.x * 10), int(c.y * 10), int(c.z * 10));
    auto [it, inserted] = group_of_colour.emplace(key, int(group_of_colour.size()));
    group[s] = it->second;
  }

  std::map<std::array<uint8_t, 3>, int> material_of_label;
  for (size_t m = 0; m < profile.materials.size(); ++m)
    material_of_label[profile.materials[m].label] = int(m);
  struct Tally {
    std::array<double, kMixingMaterials> measured{}, expected{};
    size_t voxels = 0;
  };
  std::vector<Tally> tallies(group_of_colour.size());
  std::set<std::array<uint8_t, 3>> colours_seen;
  openvdb::FloatGrid::ConstAccessor sdf(job.grid.sdf->tree());
  const openvdb::Int32Grid::Ptr nearest_grid = compute_nearest_samples(job.grid, 0.3, 0.15);
  openvdb::Int32Grid::ConstAccessor nearest(nearest_grid->tree());
  const double h = job.grid.voxel_mm;
  int mixing_index[kMixingMaterials];
  for (int m = 0; m < kMixingMaterials; ++m)
    mixing_index[m] = profile.material_index(MaterialRole(m));
  for (size_t k = 0; k < files.size(); ++k) {
    const RgbImage slice = read_png(files[k]);
    ASSERT_EQ(slice.width, first.width);
    ASSERT_EQ(slice.height, first.height);
    for (int row = 0; row < slice.height; ++row)
      for (int col = 0; col < slice.width; ++col) {
        const uint8_t* p = &slice.pixels[(size_t(row) * size_t(slice.width) + size_t(col)) * 3];
        const std::array<uint8_t, 3> rgb{p[0], p[1], p[2]};
        if (rgb == std::array<uint8_t, 3>{0, 0, 0}) continue;
        colours_seen.insert(rgb);
        auto label = material_of_label.find(rgb);
        ASSERT_NE(label, material_of_label.end()) << "colour not a label in " << files[k];
        const openvdb::Vec3R at((col + 0.5) * job.printer.pitch_x_mm / h,
                                (slice.height - 1 - row + 0.5) * job.printer.pitch_y_mm / h,
                                (double(k) + 0.5) * job.printer.layer_mm / h);
        // Deep voxels have no nearest sample: skip them before the costlier distance lookup.
        const int s = nearest.getValue(openvdb::Coord::round(at));
        if (s < 0 || group[size_t(s)] < 0) continue;
        const double d = openvdb::tools::BoxSampler::sample(sdf, at);
        if (d > 0.0 || d < -0.1) continue;
        Tally& t = tallies[size_t(group[size_t(s)])];
        const Cmykw mix = profile.cmykw.lookup(glm::dvec3(samples[size_t(s)].target));
        for (int m = 0; m < kMixingMaterials; ++m) {
          t.expected[size_t(m)] += mix[size_t(m)];
          if (label->second == mixing_index[m]) t.measured[size_t(m)] += 1.0;
        }
        ++t.voxels;
      }
  }
  EXPECT_GE(colours_seen.size(), 3u);
  int regions_checked = 0;
  for (const Tally& t : tallies) {
    if (t.voxels < 5000) continue;
    ++regions_checked;
    for (int m = 0; m < kMixingMaterials; ++m)
      EXPECT_NEAR(t.measured[size_t(m)] / double(t.voxels),
                  t.expected[size_t(m)] / double(t.voxels), 0.05)
          << "material " << m << " over " << t.voxels << " shell voxels";
  }
  EXPECT_GE(regions_checked, 1);
  std::printf("checked %d uniform regions of the outer 0.1 mm\n", regions_checked);
}

TEST(DirectPrint, Duck) {
  UNSCATTER_SHARED_DATA(data);
  check_direct_print(data / "meshes/duck/Duck.glb", "");
}

TEST(DirectPrint, Spot) {
  UNSCATTER_SHARED_DATA(data);
  check_direct_print(data / "meshes/spot/spot.obj", "");
}

// ---- The surface samples' target colours against the model's texture itself ----
// The tests above take the expected mixture through the program's own colour look-up, so they
// cannot see a target colour that is wrong before it (texture decoding, texture coordinates,
// sRGB). These read the texture and the texture coordinates from the model file with code of
// their own and compare texel by texel.

/// sRGB encoding (IEC 61966-2-1) of a linear value, written here rather than taken from
/// core/color so that the check shares no code with what it checks.
double encode_srgb(double linear) {
  linear = std::clamp(linear, 0.0, 1.0);
  return linear <= 0.0031308 ? 12.92 * linear : 1.055 * std::pow(linear, 1.0 / 2.4) - 0.055;
}

/// What the model file says about its colour: the colour texture as stored (8-bit sRGB, row 0
/// at the top) and the texture coordinates of each triangle's corners in glTF's convention
/// (v down: (0,0) is the top-left corner of the image's first texel).
struct FileColour {
  RgbImage texture;
  std::vector<std::array<glm::dvec2, 3>> triangle_uvs;  ///< in the file's triangle order
};

/// A binary glTF's one textured primitive. Fails the test for anything that would make the
/// colour more than the texel (a base colour factor, vertex colours, a texture transform, a
/// second texture coordinate set), so a changed model cannot pass by accident.
void read_glb_colour(const fs::path& glb, const fs::path& scratch, FileColour& out) {
  const std::string bytes = testing::read_file(glb);
  const auto u32 = [&](size_t at) {
    uint32_t v = 0;
    std::memcpy(&v, bytes.data() + at, 4);
    return v;
  };
  ASSERT_GE(bytes.size(), 28u);
  ASSERT_EQ(u32(0), 0x46546C67u);  // "glTF"
  const size_t json_length = u32(12), bin_at = 20 + json_length + 8;
  ASSERT_EQ(u32(16), 0x4E4F534Au);                    // "JSON"
  ASSERT_EQ(u32(20 + json_length + 4), 0x004E4942u);  // "BIN\0"
  const nlohmann::json gltf = nlohmann::json::parse(bytes.substr(20, json_length));
  const auto view_bytes = [&](int view) {
    const nlohmann::json& v = gltf.at("bufferViews").at(size_t(view));
    return bin_at + v.value("byteOffset", size_t(0));
  };

  ASSERT_EQ(gltf.at("meshes").size(), 1u);
  ASSERT_EQ(gltf.at("meshes").at(0).at("primitives").size(), 1u);
  const nlohmann::json& primitive = gltf.at("meshes").at(0).at("primitives").at(0);
  ASSERT_EQ(primitive.value("mode", 4), 4);  // triangles
  ASSERT_FALSE(primitive.at("attributes").contains("COLOR_0"));
  const nlohmann::json& material = gltf.at("materials").at(primitive.at("material").get<size_t>());
  const nlohmann::json& pbr = material.at("pbrMetallicRoughness");
  if (pbr.contains("baseColorFactor")) {
    for (const auto& f : pbr.at("baseColorFactor")) ASSERT_EQ(f.get<double>(), 1.0);
  }
  const nlohmann::json& texture_info = pbr.at("baseColorTexture");
  ASSERT_EQ(texture_info.value("texCoord", 0), 0);
  ASSERT_FALSE(texture_info.contains("extensions"));  // KHR_texture_transform
  const nlohmann::json& texture = gltf.at("textures").at(texture_info.at("index").get<size_t>());
  const nlohmann::json& image = gltf.at("images").at(texture.at("source").get<size_t>());
  ASSERT_EQ(image.at("mimeType").get<std::string>(), "image/png");
  const int image_view = image.at("bufferView").get<int>();
  const fs::path png = scratch / "texture.png";
  testing::write_file(
      png,
      bytes.substr(view_bytes(image_view),
                   gltf.at("bufferViews").at(size_t(image_view)).at("byteLength").get<size_t>()));
  out.texture = read_png(png);

  const nlohmann::json& index_accessor =
      gltf.at("accessors").at(primitive.at("indices").get<size_t>());
  const nlohmann::json& uv_accessor =
      gltf.at("accessors").at(primitive.at("attributes").at("TEXCOORD_0").get<size_t>());
  ASSERT_EQ(uv_accessor.at("componentType").get<int>(), 5126);  // float
  ASSERT_EQ(uv_accessor.at("type").get<std::string>(), "VEC2");
  const int index_type = index_accessor.at("componentType").get<int>();
  const size_t index_size = index_type == 5121 ? 1 : (index_type == 5123 ? 2 : 4);
  const size_t index_at = view_bytes(index_accessor.at("bufferView").get<int>()) +
                          index_accessor.value("byteOffset", size_t(0));
  const nlohmann::json& uv_view =
      gltf.at("bufferViews").at(uv_accessor.at("bufferView").get<size_t>());
  const size_t uv_at = view_bytes(uv_accessor.at("bufferView").get<int>()) +
                       uv_accessor.value("byteOffset", size_t(0));
  const size_t uv_stride = uv_view.value("byteStride", size_t(8));
  const size_t count = index_accessor.at("count").get<size_t>();
  ASSERT_EQ(count % 3, 0u);
  for (size_t t = 0; t < count / 3; ++t) {
    std::array<glm::dvec2, 3> corners;
    for (size_t k = 0; k < 3; ++k) {
      uint32_t index = 0;
      std::memcpy(&index, bytes.data() + index_at + (3 * t + k) * index_size, index_size);
      float uv[2];
      std::memcpy(uv, bytes.data() + uv_at + size_t(index) * uv_stride, sizeof uv);
      corners[k] = glm::dvec2(uv[0], uv[1]);  // glTF: as stored
    }
    out.triangle_uvs.push_back(corners);
  }
}

/// An OBJ whose one material is `map_Kd` without `Kd` (the texture as it is); faces are
/// fanned into triangles in file order.
void read_obj_colour(const fs::path& obj, FileColour& out) {
  std::istringstream text(testing::read_file(obj));
  std::vector<glm::dvec2> vt;
  std::string line, mtllib;
  while (std::getline(text, line)) {
    std::istringstream words(line);
    std::string keyword;
    words >> keyword;
    if (keyword == "mtllib") words >> mtllib;
    if (keyword == "vt") {
      double u = 0, v = 0;
      words >> u >> v;
      vt.emplace_back(u, 1.0 - v);  // OBJ's v points up, glTF's down
    }
    if (keyword != "f") continue;
    std::vector<glm::dvec2> corners;
    std::string vertex;
    while (words >> vertex) {
      const size_t slash = vertex.find('/');
      ASSERT_NE(slash, std::string::npos) << "face without texture coordinates: " << line;
      const long i = std::stol(vertex.substr(slash + 1));
      corners.push_back(vt.at(size_t(i > 0 ? i - 1 : long(vt.size()) + i)));
    }
    for (size_t k = 2; k < corners.size(); ++k)
      out.triangle_uvs.push_back({corners[0], corners[k - 1], corners[k]});
  }
  ASSERT_FALSE(mtllib.empty());
  std::istringstream mtl(testing::read_file(obj.parent_path() / mtllib));
  std::string map_kd;
  while (std::getline(mtl, line)) {
    std::istringstream words(line);
    std::string keyword;
    words >> keyword;
    ASSERT_NE(keyword, "Kd") << "a Kd would multiply the texture";
    if (keyword == "map_Kd") words >> map_kd;
  }
  ASSERT_FALSE(map_kd.empty());
  out.texture = read_png(obj.parent_path() / map_kd);
}

// Prepares the 30 mm direct job in-process and compares each surface sample whose texture
// neighbourhood is uniform with the texel there. Uniform: the 4 x 4 texels around the sample's
// texture coordinate are identical, which covers the 2 x 2 a bilinear lookup reads with a
// texel to spare either side (in case the coordinate is off by a fraction of a texel), so
// bilinear or nearest filtering, and where exactly texel centres sit, cannot matter.
void check_targets_against_texture(const fs::path& model, const FileColour& file) {
  ASSERT_GT(file.texture.width, 4);
  ASSERT_GT(file.texture.height, 4);
  Diagnostics diagnostics;
  JobSettings settings = testing::direct_settings();
  settings.placement.size_mm = 30.0;
  const JobState job =
      prepare_job(load_mesh(model, diagnostics), j750(), settings, null_interrupter(), diagnostics);
  const Scene& scene = job.scene;  // placed in the printer frame: positions in mm
  ASSERT_EQ(scene.triangles.size(), file.triangle_uvs.size());
  ASSERT_EQ(scene.uvs.size(), scene.positions.size());

  // The program's texture coordinates are the file's (the v flip of OBJ included): triangle
  // for triangle in file order, each corner equal to one of the file's corners (winding
  // repairs may have turned a triangle round). 1e-6: float storage of values in [0, 1].
  size_t uv_mismatches = 0;
  for (size_t t = 0; t < scene.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const glm::dvec2 uv(scene.uvs[scene.triangles[t][k]]);
      bool found = false;
      for (const glm::dvec2& corner : file.triangle_uvs[t])
        found = found || std::max(std::abs(uv.x - corner.x), std::abs(uv.y - corner.y)) < 1e-6;
      uv_mismatches += !found;
    }
  EXPECT_EQ(uv_mismatches, 0u) << "of " << 3 * scene.triangles.size() << " triangle corners";

  const RgbImage& tex = file.texture;
  const auto texel = [&](int x, int y) {
    const uint8_t* p = &tex.pixels[(size_t(y) * size_t(tex.width) + size_t(x)) * 3];
    return std::array<uint8_t, 3>{p[0], p[1], p[2]};
  };
  size_t checked = 0, wrong = 0;
  double worst = 0.0;
  std::string first_wrong;
  std::set<std::array<uint8_t, 3>> colours;
  for (const SurfaceSample& sample : job.grid.samples) {
    ASSERT_LT(sample.triangle, scene.triangles.size());
    const glm::uvec3 t = scene.triangles[sample.triangle];
    const glm::dvec3 centre =
        glm::dvec3(sample.voxel.x(), sample.voxel.y(), sample.voxel.z()) * job.grid.voxel_mm;
    const glm::dvec3 b = closest_point_barycentric(centre, glm::dvec3(scene.positions[t.x]),
                                                   glm::dvec3(scene.positions[t.y]),
                                                   glm::dvec3(scene.positions[t.z]));
    glm::dvec2 uv = b.x * glm::dvec2(scene.uvs[t.x]) + b.y * glm::dvec2(scene.uvs[t.y]) +
                    b.z * glm::dvec2(scene.uvs[t.z]);
    // Both models' samplers repeat: whole periods change no texel.
    uv -= glm::dvec2(std::floor(uv.x), std::floor(uv.y));
    // glTF: texel i covers [i, i+1) / width, its centre at (i + 0.5) / width.
    const int i = int(std::floor(uv.x * tex.width - 0.5));
    const int j = int(std::floor(uv.y * tex.height - 0.5));
    if (i < 1 || j < 1 || i + 2 >= tex.width || j + 2 >= tex.height) continue;
    const std::array<uint8_t, 3> c = texel(i, j);
    bool uniform = true;
    for (int dy = -1; dy <= 2 && uniform; ++dy)
      for (int dx = -1; dx <= 2 && uniform; ++dx) uniform = texel(i + dx, j + dy) == c;
    if (!uniform) continue;
    ++checked;
    colours.insert(c);
    // Half a code value: the right target is the texel's own 8-bit value decoded to linear,
    // which encodes back to within ~1e-4 of it; an error of a whole code value or more (no or
    // a wrong sRGB decode, a swapped channel, the wrong texel) is a different colour.
    double error = 0.0;
    for (int ch = 0; ch < 3; ++ch)
      error = std::max(error, std::abs(encode_srgb(sample.target[ch]) * 255.0 - c[size_t(ch)]));
    worst = std::max(worst, error);
    if (error > 0.5 && wrong++ == 0)
      first_wrong = "texel (" + std::to_string(i) + ", " + std::to_string(j) + ") sRGB " +
                    std::to_string(c[0]) + " " + std::to_string(c[1]) + " " + std::to_string(c[2]) +
                    ", target encodes to " + std::to_string(encode_srgb(sample.target.x) * 255.0) +
                    " " + std::to_string(encode_srgb(sample.target.y) * 255.0) + " " +
                    std::to_string(encode_srgb(sample.target.z) * 255.0);
  }
  EXPECT_EQ(wrong, 0u) << "of " << checked << " samples; first: " << first_wrong;
  // A few hundred samples over several colours, or the comparison says little.
  EXPECT_GE(checked, 300u);
  EXPECT_GE(colours.size(), 3u);
  std::printf("%zu samples on uniform texels (%zu colours) of %zu; worst %.4f code values\n",
              checked, colours.size(), job.grid.samples.size(), worst);
}

TEST(SurfaceTargets, DuckSamplesCarryTheirTexel) {
  UNSCATTER_SHARED_DATA(data);
  testing::TempDir dir;
  FileColour file;
  read_glb_colour(data / "meshes/duck/Duck.glb", dir.path, file);
  if (HasFatalFailure()) return;
  check_targets_against_texture(data / "meshes/duck/Duck.glb", file);
}

TEST(SurfaceTargets, SpotSamplesCarryTheirTexel) {
  UNSCATTER_SHARED_DATA(data);
  FileColour file;
  read_obj_colour(data / "meshes/spot/spot.obj", file);
  if (HasFatalFailure()) return;
  check_targets_against_texture(data / "meshes/spot/spot.obj", file);
}

// One-line error, non-zero exit, and no output folder (not even a partial one).
void expect_refused(const std::string& args, const fs::path& out, const std::string& needle) {
  std::string log;
  const int rc = testing::run_unscatter(args + " --out '" + out.string() + "' --quiet", &log);
  EXPECT_NE(rc, 0) << log;
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 1) << log;
  EXPECT_NE(log.find(needle), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(fs::path(out.string() + ".partial")));
}

TEST(DirectPrint, TruncatedGlbIsRefused) {
  UNSCATTER_SHARED_DATA(data);
  testing::TempDir dir;
  std::ifstream in(data / "meshes/duck/Duck.glb", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), {});
  const fs::path cut = dir.path / "cut.glb";
  std::ofstream(cut, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size() / 3));
  expect_refused("print '" + cut.string() + "' --size-mm 30", dir.path / "out", "cut.glb");
}

// A box without its -x side: the winding number would close it, but the hole is the whole side,
// wider than half the model, so it is refused unless --allow-open; with it, it prints closed.
TEST(DirectPrint, HoleWiderThanHalfTheModelIsRefusedUnlessAllowOpen) {
  testing::TempDir dir;
  const fs::path obj = dir.path / "open.obj";
  std::ofstream(obj)
      << "v 0 0 0\nv 10 0 0\nv 10 10 0\nv 0 10 0\nv 0 0 10\nv 10 0 10\nv 10 10 10\nv 0 10 10\n"
         "f 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\nf 2 3 7\nf 2 7 6\n"
         "f 3 4 8\nf 3 8 7\n";  // the -x side is missing
  expect_refused("print '" + obj.string() + "' --up z", dir.path / "out",
                 "hole 14.1 mm across, more than 50 % of the model's 10.0 mm");
  std::string log;
  ASSERT_EQ(testing::run_unscatter("print '" + obj.string() +
                                       "' --up z --mode direct --quiet "
                                       "--allow-open --out '" +
                                       (dir.path / "out").string() + "'",
                                   &log),
            0)
      << log;
  EXPECT_NE(log.find("closed 1 hole"), std::string::npos) << log;
  const nlohmann::json manifest =
      nlohmann::json::parse(std::ifstream(dir.path / "out" / "job.json"));
  EXPECT_EQ(manifest["repair"]["open_edges"].get<int>(), 4);
  EXPECT_EQ(manifest["repair"]["holes_closed"].get<int>(), 1);
  // Closed, the box is solid: its middle slice is material all across.
  const auto files = testing::slice_files(dir.path / "out");
  const RgbImage mid = read_png(files[files.size() / 2]);
  size_t empty = 0;
  for (size_t p = 0; p < mid.pixels.size(); p += 3)
    empty += mid.pixels[p] == 0 && mid.pixels[p + 1] == 0 && mid.pixels[p + 2] == 0;
  EXPECT_LT(double(empty), 0.05 * double(mid.pixels.size() / 3));
}

// An open mesh printed anyway: every warning line, from print and from preview, carries one
// "warning:" prefix (the readers' and the job's messages have none; the host adds it).
TEST(DirectPrint, WarningsCarryOnePrefix) {
  testing::TempDir dir;
  const fs::path obj = dir.path / "open.obj";
  std::ofstream(obj) << "mtllib gone.mtl\nv 0 0 0\nv 4 0 0\nv 0 4 0\nv 0 0 4\n"
                        "f 1 2 3\nf 1 2 4\nf 1 4 3\n";  // one face missing
  for (const std::string& command :
       {"print '" + obj.string() + "' --mode direct --allow-open --quiet --out '" +
            (dir.path / "out").string() + "'",
        "preview '" + obj.string() + "' --allow-open --quiet --width 8 --paths 2 --out '" +
            (dir.path / "p.png").string() + "'"}) {
    std::string log;
    ASSERT_EQ(testing::run_unscatter(command, &log), 0) << log;
    int warnings = 0;
    std::istringstream lines(log);
    for (std::string line; std::getline(lines, line);) {
      if (line.find("warning") == std::string::npos) continue;
      ++warnings;
      EXPECT_EQ(line.rfind("warning: ", 0), 0u) << line;
      EXPECT_NE(line.find("open.obj: "), std::string::npos) << line;
      EXPECT_EQ(line.find("warning:", 1), std::string::npos) << line;
    }
    EXPECT_GE(warnings, 2) << log;  // the missing .mtl and the open edges
  }
}

TEST(DirectPrint, ObjectLargerThanTheTrayIsRefused) {
  UNSCATTER_SHARED_DATA(data);
  testing::TempDir dir;
  expect_refused("print '" + (data / "meshes/duck/Duck.glb").string() + "' --size-mm 600",
                 dir.path / "out", "larger than the tray");
}

// A texture that is not there is an error naming it; with --allow-missing-textures the print
// warns and takes the material's Kd.
TEST(DirectPrint, MissingTextureIsRefusedUnlessAllowedThenPrintsTheFallbackColour) {
  testing::TempDir dir;
  const fs::path obj = dir.path / "cube.obj";
  std::ofstream(dir.path / "cube.mtl") << "newmtl red\nKd 0.8 0.05 0.05\nmap_Kd gone.png\n";
  std::ofstream(obj) << "mtllib cube.mtl\nusemtl red\n"
                        "v 0 0 0\nv 4 0 0\nv 4 4 0\nv 0 4 0\nv 0 0 4\nv 4 0 4\nv 4 4 4\nv 0 4 4\n"
                        "f 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\nf 2 3 7\nf 2 7 6\n"
                        "f 3 4 8\nf 3 8 7\nf 4 1 5\nf 4 5 8\n";
  std::string log;
  const fs::path out = dir.path / "out";
  expect_refused("print '" + obj.string() + "' --up z --mode direct", out,
                 "texture 'gone.png' not found");
  ASSERT_EQ(testing::run_unscatter("print '" + obj.string() + "' --up z --mode direct --out '" +
                                       out.string() + "' --quiet --allow-missing-textures",
                                   &log),
            0)
      << log;
  EXPECT_NE(log.find("warning: cube.obj: texture 'gone.png' not found"), std::string::npos) << log;
  // The outer layers must carry the red Kd: magenta and yellow, hardly any cyan.
  const PrinterProfile profile = j750();
  const auto files = testing::slice_files(out);
  const RgbImage mid = read_png(files[files.size() / 2 > 80 ? 80 : files.size() / 2]);
  std::map<std::array<uint8_t, 3>, int> counts;
  for (size_t p = 0; p < mid.pixels.size(); p += 3)
    ++counts[{mid.pixels[p], mid.pixels[p + 1], mid.pixels[p + 2]}];
  const auto label = [&](MaterialRole r) { return profile.material(r).label; };
  EXPECT_GT(counts[label(MaterialRole::Magenta)], 100);
  EXPECT_GT(counts[label(MaterialRole::Magenta)], 5 * counts[label(MaterialRole::Cyan)]);
}

TEST(DirectPrint, ExistingOutputNeedsForce) {
  testing::TempDir dir;
  const fs::path out = dir.path / "out";
  fs::create_directories(out);
  std::string log;
  EXPECT_NE(testing::run_unscatter("print nothing.obj --out '" + out.string() + "'", &log), 0);
  EXPECT_NE(log.find("already exists"), std::string::npos) << log;
}

}  // namespace
}  // namespace unscatter

namespace unscatter {
namespace {

TEST(DirectPrint, SameBytesWithOneAndTwoThreadsAndDemoModelPrints) {
  testing::TempDir dir;
  std::string log;
  ASSERT_EQ(
      testing::run_unscatter("demo-model --out '" + (dir.path / "model").string() + "'", &log), 0)
      << log;
  const std::string model = (dir.path / "model" / "demo.obj").string();
  for (int threads : {1, 2}) {
    const std::string out = (dir.path / ("t" + std::to_string(threads))).string();
    ASSERT_EQ(testing::run_unscatter("print '" + model +
                                         "' --up z --size-mm 8 --mode direct --quiet --threads " +
                                         std::to_string(threads) + " --out '" + out + "'",
                                     &log),
              0)
        << log;
  }
  const auto a = testing::slice_files(dir.path / "t1"), b = testing::slice_files(dir.path / "t2");
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GE(a.size(), 30u);
  for (size_t i = 0; i < a.size(); ++i) {
    std::ifstream fa(a[i], std::ios::binary), fb(b[i], std::ios::binary);
    const std::string sa((std::istreambuf_iterator<char>(fa)), {}),
        sb((std::istreambuf_iterator<char>(fb)), {});
    ASSERT_EQ(sa, sb) << a[i].filename();
  }
}

// A model file whose name is not UTF-8 (Latin-1, as old archives have them) prints: the name
// goes into job.json with its bad byte replaced, where writing the manifest used to throw at
// the very end of the job ("internal error: invalid UTF-8 byte").
TEST(DirectPrint, ModelNameThatIsNotUtf8Prints) {
  testing::TempDir dir;
  std::string log;
  ASSERT_EQ(
      testing::run_unscatter("demo-model --out '" + (dir.path / "model").string() + "'", &log), 0)
      << log;
  const fs::path latin1 = dir.path / "model" / "d\xe9mo.obj";  // "démo" in Latin-1
  fs::copy_file(dir.path / "model" / "demo.obj", latin1);
  const fs::path out = dir.path / "job";
  ASSERT_EQ(testing::run_unscatter("print '" + latin1.string() +
                                       "' --up z --size-mm 4 --mode direct --quiet --out '" +
                                       out.string() + "'",
                                   &log),
            0)
      << log;
  const nlohmann::json job = nlohmann::json::parse(testing::read_file(out / "job.json"));
  EXPECT_NE(job.dump().find("d\xef\xbf\xbdmo.obj"), std::string::npos) << job.dump();
  EXPECT_GE(testing::slice_files(out).size(), 10u);
}

}  // namespace
}  // namespace unscatter
