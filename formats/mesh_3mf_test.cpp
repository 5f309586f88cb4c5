// The 3MF reader: the demo model written by lib3mf loads to the scene of its OBJ and prints the
// same slices; colour groups, base materials, units, build-item and component transforms;
// the 3MF Consortium's sample files; broken packages end in one-line errors naming the file,
// the element and the problem.
#include <Model/COM/NMR_DLLInterfaces.h>
#include <gtest/gtest.h>
#include <zip.h>

#include <algorithm>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "core/common/error.h"
#include "formats/mesh_io.h"
#include "formats/mesh_io_detail.h"
#include "tests/test_support.h"

namespace unscatter {
namespace {

namespace fs = std::filesystem;
using testing::read_file;
using testing::TempDir;
using testing::write_file;

#define LIB3MF_OK_OR_FAIL(call) ASSERT_EQ((call), LIB3MF_OK) << #call

/// Writes `scene` as a 3MF with lib3mf: one mesh object, one build item with `transform`
/// (identity when null), `unit`; triangles of a textured material get texture coordinates
/// (v flipped back to 3MF's up) on `texture_png`, those of a scene with colours get them as
/// per-corner sRGB colours.
void write_3mf(const Scene& scene, const fs::path& path, const std::string& texture_png = {},
               DWORD unit = NMR::MODELUNIT_MILLIMETER,
               const NMR::MODELTRANSFORM* transform = nullptr) {
  NMR::PLib3MFModel* model = nullptr;
  LIB3MF_OK_OR_FAIL(NMR::lib3mf_createmodel(&model));
  LIB3MF_OK_OR_FAIL(NMR::lib3mf_model_setunit(model, unit));
  NMR::PLib3MFModelMeshObject* mesh = nullptr;
  LIB3MF_OK_OR_FAIL(NMR::lib3mf_model_addmeshobject(model, &mesh));
  std::vector<NMR::MODELMESHVERTEX> vertices;
  for (const glm::vec3& p : scene.positions) vertices.push_back({{p.x, p.y, p.z}});
  std::vector<NMR::MODELMESHTRIANGLE> triangles;
  for (const glm::uvec3& t : scene.triangles) triangles.push_back({{t.x, t.y, t.z}});
  LIB3MF_OK_OR_FAIL(NMR::lib3mf_meshobject_setgeometry(
      mesh, vertices.data(), DWORD(vertices.size()), triangles.data(), DWORD(triangles.size())));
  DWORD texture_id = 0;
  if (!texture_png.empty()) {
    NMR::PLib3MFModelAttachment* attachment = nullptr;
    LIB3MF_OK_OR_FAIL(NMR::lib3mf_model_addattachmentutf8(
        model, const_cast<char*>("/3D/Textures/texture.png"),
        const_cast<char*>("http://schemas.microsoft.com/3dmanufacturing/2013/01/3dtexture"),
        &attachment));
    std::string bytes = texture_png;
    LIB3MF_OK_OR_FAIL(NMR::lib3mf_attachment_readfrombuffer(
        attachment, reinterpret_cast<BYTE*>(bytes.data()), bytes.size()));
    NMR::PLib3MFModelTexture2D* texture = nullptr;
    LIB3MF_OK_OR_FAIL(NMR::lib3mf_model_addtexture2dfromattachment(model, attachment, &texture));
    LIB3MF_OK_OR_FAIL(NMR::lib3mf_texture2d_setcontenttype(texture, NMR::MODELTEXTURETYPE_PNG));
    LIB3MF_OK_OR_FAIL(NMR::lib3mf_resource_getresourceid(texture, &texture_id));
  }
  NMR::PLib3MFPropertyHandler* properties = nullptr;
  LIB3MF_OK_OR_FAIL(NMR::lib3mf_meshobject_createpropertyhandler(mesh, &properties));
  auto srgb_byte = [](float linear) {
    const auto& table = mesh_detail::srgb8_table();
    return BYTE(std::min_element(
                    table.begin(), table.end(),
                    [&](float a, float b) { return std::abs(a - linear) < std::abs(b - linear); }) -
                table.begin());
  };
  for (size_t t = 0; t < scene.triangles.size(); ++t) {
    const SurfaceMaterial& material = scene.materials[size_t(scene.triangle_material[t])];
    if (material.texture >= 0 && texture_id != 0) {
      NMR::MODELMESHTEXTURE2D coords{};
      coords.m_nTextureID = texture_id;
      for (int c = 0; c < 3; ++c) {
        const glm::vec2 uv = scene.uvs[scene.triangles[t][c]];
        coords.m_fU[c] = uv.x;
        coords.m_fV[c] = 1.0f - uv.y;
      }
      LIB3MF_OK_OR_FAIL(NMR::lib3mf_propertyhandler_settexture(properties, DWORD(t), &coords));
    } else if (!scene.colors.empty()) {
      NMR::MODELMESH_TRIANGLECOLOR_SRGB colors{};
      for (int c = 0; c < 3; ++c) {
        const glm::vec3 color = scene.colors[scene.triangles[t][c]];
        colors.m_Colors[c] = {srgb_byte(color.r), srgb_byte(color.g), srgb_byte(color.b), 255};
      }
      LIB3MF_OK_OR_FAIL(
          NMR::lib3mf_propertyhandler_setgradientcolor(properties, DWORD(t), &colors));
    }
  }
  // lib3mf refuses to write triangle properties without an object default.
  NMR::PLib3MFDefaultPropertyHandler* defaults = nullptr;
  LIB3MF_OK_OR_FAIL(NMR::lib3mf_object_createdefaultpropertyhandler(mesh, &defaults));
  NMR::MODELMESHCOLOR_SRGB white{255, 255, 255, 255};
  LIB3MF_OK_OR_FAIL(NMR::lib3mf_defaultpropertyhandler_setcolor(defaults, &white));
  NMR::PLib3MFModelBuildItem* item = nullptr;
  LIB3MF_OK_OR_FAIL(NMR::lib3mf_model_addbuilditem(
      model, mesh, const_cast<NMR::MODELTRANSFORM*>(transform), &item));
  NMR::PLib3MFModelWriter* writer = nullptr;
  LIB3MF_OK_OR_FAIL(NMR::lib3mf_model_querywriter(model, "3mf", &writer));
  LIB3MF_OK_OR_FAIL(NMR::lib3mf_writer_writetofileutf8(writer, path.string().c_str()));
  for (NMR::PLib3MFBase* handle :
       {writer, item, defaults, properties, static_cast<NMR::PLib3MFBase*>(mesh), model})
    NMR::lib3mf_release(handle);
}

/// A package written entry by entry (for files lib3mf would not write).
void write_package(const fs::path& path,
                   const std::vector<std::pair<std::string, std::string>>& entries) {
  int error = 0;
  zip_t* archive = zip_open(path.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &error);
  ASSERT_NE(archive, nullptr);
  for (const auto& [name, bytes] : entries) {
    zip_source_t* source = zip_source_buffer(archive, bytes.data(), bytes.size(), 0);
    ASSERT_GE(zip_file_add(archive, name.c_str(), source, ZIP_FL_OVERWRITE), 0);
  }
  ASSERT_EQ(zip_close(archive), 0);
}

const char* kContentTypes =
    "<?xml version=\"1.0\" encoding=\"UTF-8\"?><Types "
    "xmlns=\"http://schemas.openxmlformats.org/package/2006/content-types\"><Default "
    "Extension=\"rels\" ContentType=\"application/vnd.openxmlformats-package.relationships+xml\"/>"
    "<Default Extension=\"model\" "
    "ContentType=\"application/vnd.ms-package.3dmanufacturing-3dmodel+xml\"/></Types>";
const char* kRels =
    "<?xml version=\"1.0\" encoding=\"UTF-8\"?><Relationships "
    "xmlns=\"http://schemas.openxmlformats.org/package/2006/relationships\"><Relationship "
    "Target=\"/3D/3dmodel.model\" Id=\"rel0\" "
    "Type=\"http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel\"/></Relationships>";

/// A 3MF of one model part with `resources` and `build` as given.
void write_model(const fs::path& path, const std::string& resources, const std::string& build) {
  write_package(path, {{"[Content_Types].xml", kContentTypes},
                       {"_rels/.rels", kRels},
                       {"3D/3dmodel.model",
                        "<?xml version=\"1.0\" encoding=\"UTF-8\"?><model unit=\"millimeter\" "
                        "xmlns=\"http://schemas.microsoft.com/3dmanufacturing/core/2015/02\" "
                        "xmlns:m=\"http://schemas.microsoft.com/3dmanufacturing/material/"
                        "2015/02\"><resources>" +
                            resources + "</resources><build>" + build + "</build></model>"}});
}

const char* kTetraMesh =
    "<mesh><vertices><vertex x=\"0\" y=\"0\" z=\"0\"/><vertex x=\"4\" y=\"0\" z=\"0\"/>"
    "<vertex x=\"0\" y=\"4\" z=\"0\"/><vertex x=\"0\" y=\"0\" z=\"4\"/></vertices><triangles>"
    "<triangle v1=\"0\" v2=\"2\" v3=\"1\"/><triangle v1=\"0\" v2=\"1\" v3=\"3\"/>"
    "<triangle v1=\"0\" v2=\"3\" v3=\"2\"/><triangle v1=\"1\" v2=\"2\" "
    "v3=\"3\"/></triangles></mesh>";

// The acceptance case: the demo model (a textured 20 mm cube) written by lib3mf loads to the
// OBJ's scene, bit for bit, and prints the same slices.
TEST(MeshIo3mf, DemoModelLoadsAndPrintsAsItsObj) {
  TempDir dir;
  std::string log;
  ASSERT_EQ(testing::run_unscatter("demo-model --out '" + (dir.path / "demo").string() + "'", &log),
            0)
      << log;
  Diagnostics diagnostics;
  const Scene obj = load_mesh(dir.path / "demo/demo.obj", diagnostics);
  ASSERT_EQ(obj.textures.size(), 1u);
  write_3mf(obj, dir.path / "demo.3mf", read_file(dir.path / "demo/demo_texture.png"));
  const Scene scene = load_mesh(dir.path / "demo.3mf", diagnostics);
  EXPECT_TRUE(diagnostics.warnings().empty()) << diagnostics.warnings().front();
  ASSERT_EQ(scene.positions, obj.positions);
  EXPECT_EQ(scene.uvs, obj.uvs);
  EXPECT_EQ(scene.triangles, obj.triangles);
  EXPECT_TRUE(scene.colors.empty());
  EXPECT_TRUE(scene.normals.empty());
  EXPECT_EQ(scene.native_unit_mm, 1.0);
  ASSERT_EQ(scene.textures.size(), 1u);
  EXPECT_EQ(scene.textures[0].texels, obj.textures[0].texels);
  for (size_t t = 0; t < scene.triangles.size(); ++t)
    EXPECT_EQ(scene.materials[size_t(scene.triangle_material[t])].texture, 0);

  const std::string options = "--up z --size-mm 8";
  EXPECT_EQ(testing::direct_print_slices(dir.path / "demo/demo.obj", dir.path / "obj.job", options),
            testing::direct_print_slices(dir.path / "demo.3mf", dir.path / "3mf.job", options));
}

// Per-corner colours (a colour group), base materials' display colours, the unit, and a
// build item's transform.
TEST(MeshIo3mf, ColoursBaseMaterialsUnitsAndTransforms) {
  TempDir dir;
  write_model(dir.path / "colours.3mf",
              "<basematerials id=\"1\"><base name=\"red\" displaycolor=\"#C80A14\"/>"
              "<base name=\"blue\" displaycolor=\"#0000FFFF\"/></basematerials>"
              "<m:colorgroup id=\"2\"><m:color color=\"#FF0000\"/><m:color color=\"#00FF00\"/>"
              "<m:color color=\"#0000FF\"/></m:colorgroup>"
              "<object id=\"3\" type=\"model\" pid=\"1\" pindex=\"1\"><mesh><vertices>"
              "<vertex x=\"0\" y=\"0\" z=\"0\"/><vertex x=\"4\" y=\"0\" z=\"0\"/>"
              "<vertex x=\"0\" y=\"4\" z=\"0\"/><vertex x=\"0\" y=\"0\" z=\"4\"/></vertices>"
              "<triangles><triangle v1=\"0\" v2=\"2\" v3=\"1\" pid=\"2\" p1=\"0\" p2=\"1\" "
              "p3=\"2\"/><triangle v1=\"0\" v2=\"1\" v3=\"3\" pid=\"1\" p1=\"0\"/>"
              "<triangle v1=\"0\" v2=\"3\" v3=\"2\"/><triangle v1=\"1\" v2=\"2\" v3=\"3\" "
              "pid=\"2\" p1=\"1\"/></triangles></mesh></object>",
              "<item objectid=\"3\" transform=\"0 1 0 -1 0 0 0 0 1 10 20 30\"/>");
  Diagnostics diagnostics;
  Scene scene = load_mesh(dir.path / "colours.3mf", diagnostics);
  EXPECT_TRUE(diagnostics.warnings().empty()) << diagnostics.warnings().front();
  ASSERT_EQ(scene.triangles.size(), 4u);
  ASSERT_EQ(scene.colors.size(), scene.positions.size());
  EXPECT_TRUE(scene.uvs.empty());
  const auto& srgb = mesh_detail::srgb8_table();
  auto corner_color = [&](size_t t, int c) { return scene.colors[scene.triangles[t][c]]; };
  // Triangle 0: a colour per corner.
  EXPECT_EQ(corner_color(0, 0), glm::vec3(srgb[255], srgb[0], srgb[0]));
  EXPECT_EQ(corner_color(0, 1), glm::vec3(srgb[0], srgb[255], srgb[0]));
  EXPECT_EQ(corner_color(0, 2), glm::vec3(srgb[0], srgb[0], srgb[255]));
  // Triangle 1: base material 0; triangle 2: the object's default (base material 1);
  // triangle 3: one colour for the whole triangle.
  for (int c = 0; c < 3; ++c) {
    EXPECT_EQ(corner_color(1, c), glm::vec3(srgb[0xC8], srgb[0x0A], srgb[0x14]));
    EXPECT_EQ(corner_color(2, c), glm::vec3(srgb[0], srgb[0], srgb[255]));
    EXPECT_EQ(corner_color(3, c), glm::vec3(srgb[0], srgb[255], srgb[0]));
  }
  // Vertex 0 shows three different colours, so it became three scene vertices.
  EXPECT_EQ(scene.positions.size(), 3u + 3u + 3u + 2u);
  // Row-vector 3MF matrix: a quarter turn about z, then the translation.
  EXPECT_EQ(scene.positions[scene.triangles[1][1]], glm::vec3(10, 24, 30));  // (4,0,0)
  EXPECT_EQ(scene.positions[scene.triangles[0][1]], glm::vec3(6, 20, 30));   // (0,4,0)

  // The unit attribute is in the XML: rewrite the package with another unit.
  write_package(
      dir.path / "cm.3mf",
      {{"[Content_Types].xml", kContentTypes},
       {"_rels/.rels", kRels},
       {"3D/3dmodel.model",
        std::string("<?xml version=\"1.0\" encoding=\"UTF-8\"?><model "
                    "unit=\"centimeter\" "
                    "xmlns=\"http://schemas.microsoft.com/3dmanufacturing/core/"
                    "2015/02\"><resources><object id=\"1\" type=\"model\">") +
            kTetraMesh + "</object></resources><build><item objectid=\"1\"/></build></model>"}});
  scene = load_mesh(dir.path / "cm.3mf", diagnostics);
  EXPECT_EQ(scene.native_unit_mm, 10.0);
  EXPECT_TRUE(scene.colors.empty());
}

// Components: an assembly object placing the same tetrahedron twice, itself placed by two
// build items, gives four copies at the composed offsets; a support object is left out.
TEST(MeshIo3mf, ComponentsAndBuildItemsAreComposed) {
  TempDir dir;
  write_model(dir.path / "assembly.3mf",
              std::string("<object id=\"1\" type=\"model\">") + kTetraMesh +
                  "</object><object id=\"2\" type=\"model\"><components><component "
                  "objectid=\"1\"/><component objectid=\"1\" transform=\"1 0 0 0 1 0 0 0 1 10 0 "
                  "0\"/></components></object><object id=\"3\" type=\"support\">" +
                  kTetraMesh + "</object>",
              "<item objectid=\"2\"/><item objectid=\"2\" transform=\"1 0 0 0 1 0 0 0 1 0 0 "
              "100\"/><item objectid=\"3\"/>");
  Diagnostics diagnostics;
  const Scene scene = load_mesh(dir.path / "assembly.3mf", diagnostics);
  ASSERT_EQ(scene.triangles.size(), 16u);
  ASSERT_EQ(scene.positions.size(), 16u);
  // Corner 2 of each copy's first triangle is the tetrahedron's vertex (4, 0, 0).
  auto vertex_1 = [&](size_t copy) { return scene.positions[scene.triangles[4 * copy][2]]; };
  EXPECT_EQ(vertex_1(0), glm::vec3(4, 0, 0));
  EXPECT_EQ(vertex_1(1), glm::vec3(14, 0, 0));
  EXPECT_EQ(vertex_1(2), glm::vec3(4, 0, 100));
  EXPECT_EQ(vertex_1(3), glm::vec3(14, 0, 100));
  ASSERT_EQ(diagnostics.warnings().size(), 1u);
  EXPECT_NE(diagnostics.warnings()[0].find("support object"), std::string::npos)
      << diagnostics.warnings()[0];
}

TEST(MeshIo3mf, BadPackagesNameFileElementAndProblem) {
  TempDir dir;
  const std::string object =
      std::string("<object id=\"1\" type=\"model\">") + kTetraMesh + "</object>";
  std::string bad_index = object;
  bad_index.replace(bad_index.find("v3=\"3\"/></triangles>"), 6, "v3=\"9\"");
  struct Case {
    std::string name, expected;
  };
  std::vector<Case> cases;
  write_file(dir.path / "text.3mf", "solid cube\nendsolid\n");
  cases.push_back({"text.3mf", "not a 3MF package (not a zip archive)"});
  write_package(dir.path / "nomodel.3mf", {{"[Content_Types].xml", kContentTypes}});
  cases.push_back({"nomodel.3mf", "cannot read the package"});
  write_model(dir.path / "nobuild.3mf", object, "");
  cases.push_back({"nobuild.3mf", "the build has no items"});
  write_model(dir.path / "index.3mf", bad_index, "<item objectid=\"1\"/>");
  cases.push_back({"index.3mf", "cannot read the package"});
  write_model(dir.path / "xml.3mf", object + "<object", "<item objectid=\"1\"/>");
  cases.push_back({"xml.3mf", "cannot read the package"});
  write_model(dir.path / "empty.3mf",
              "<object id=\"1\" type=\"model\"><mesh><vertices/><triangles/></mesh></object>",
              "<item objectid=\"1\"/>");
  cases.push_back({"empty.3mf", "no triangles"});
  for (const Case& c : cases) testing::expect_model_error(dir.path / c.name, c.expected);
  // A damaged texture is an error naming it, like the other readers' images; with
  // --allow-missing-textures a warning and white triangles.
  write_package(
      dir.path / "texture.3mf",
      {{"[Content_Types].xml", kContentTypes},
       {"_rels/.rels", kRels},
       {"3D/Textures/t.png", "not a png"},
       {"3D/_rels/3dmodel.model.rels",
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?><Relationships "
        "xmlns=\"http://schemas.openxmlformats.org/package/2006/relationships\"><Relationship "
        "Target=\"/3D/Textures/t.png\" Id=\"rel1\" "
        "Type=\"http://schemas.microsoft.com/3dmanufacturing/2013/01/3dtexture\"/>"
        "</Relationships>"},
       {"3D/3dmodel.model",
        std::string("<?xml version=\"1.0\" encoding=\"UTF-8\"?><model unit=\"millimeter\" "
                    "xmlns=\"http://schemas.microsoft.com/3dmanufacturing/core/2015/02\" "
                    "xmlns:m=\"http://schemas.microsoft.com/3dmanufacturing/material/2015/02\">"
                    "<resources><m:texture2d id=\"5\" path=\"/3D/Textures/t.png\" "
                    "contenttype=\"image/png\"/><m:texture2dgroup id=\"6\" texid=\"5\">"
                    "<m:tex2coord u=\"0\" v=\"0\"/></m:texture2dgroup><object id=\"1\" "
                    "type=\"model\" pid=\"6\" pindex=\"0\">") +
            kTetraMesh + "</object></resources><build><item objectid=\"1\"/></build></model>"}});
  testing::expect_model_error(dir.path / "texture.3mf",
                              "texture.3mf#/3D/Textures/t.png: cannot decode image");
  Diagnostics diagnostics;
  ModelLimits allow;
  allow.allow_missing_textures = true;
  const Scene scene = load_mesh(dir.path / "texture.3mf", diagnostics, allow);
  EXPECT_TRUE(scene.textures.empty());
  ASSERT_FALSE(diagnostics.warnings().empty());
  EXPECT_NE(diagnostics.warnings()[0].find("texture.3mf#/3D/Textures/t.png: cannot decode image"),
            std::string::npos)
      << diagnostics.warnings()[0];
}

// Third-party files (the 3MF Consortium's samples, BSD licence, tests/data/3mf/LICENSE): a
// sphere with a texture (netfabb's export: a colour group default, a texture 2D group) and a
// pyramid with a colour per vertex. Both load and print.
TEST(MeshIo3mf, ConsortiumSamplesLoadAndPrint) {
  const fs::path folder = testing::source_dir() / "tests/data/3mf";
  Diagnostics diagnostics;
  const Scene sphere = load_mesh(folder / "sphere_logo.3mf", diagnostics);
  ASSERT_EQ(sphere.textures.size(), 1u);
  EXPECT_EQ(sphere.textures[0].width, 1640);
  EXPECT_EQ(sphere.textures[0].height, 1655);
  EXPECT_EQ(sphere.uvs.size(), sphere.positions.size());
  EXPECT_EQ(sphere.native_unit_mm, 1.0);
  const Scene pyramid = load_mesh(folder / "pyramid_vertexcolor.3mf", diagnostics);
  EXPECT_EQ(pyramid.colors.size(), pyramid.positions.size());
  EXPECT_TRUE(pyramid.textures.empty());
  EXPECT_TRUE(diagnostics.warnings().empty()) << diagnostics.warnings().front();
  TempDir dir;
  for (const char* name : {"sphere_logo.3mf", "pyramid_vertexcolor.3mf"})
    testing::direct_print_slices(folder / name, dir.path / name, "--size-mm 6");
}

// Every prefix and many single-byte corruptions of a valid package load or end in an
// InputError: never a crash, a hang or another exception.
TEST(MeshIo3mf, CorruptedPackagesNeverCrash) {
  TempDir dir;
  write_model(dir.path / "good.3mf",
              std::string("<object id=\"1\" type=\"model\">") + kTetraMesh + "</object>",
              "<item objectid=\"1\"/>");
  const std::string good = read_file(dir.path / "good.3mf");
  const fs::path file = dir.path / "box.3mf";
  std::mt19937 rng(3);
  for (size_t length = 0; length < good.size(); length += 11)
    testing::expect_loads_or_input_error(file, good.substr(0, length),
                                         "prefix " + std::to_string(length));
  for (int i = 0; i < 300; ++i) {
    std::string bytes = good;
    const size_t at = std::uniform_int_distribution<size_t>(0, bytes.size() - 1)(rng);
    bytes[at] = char(rng() & 0xff);
    testing::expect_loads_or_input_error(file, bytes, "corruption at " + std::to_string(at));
  }
}

}  // namespace
}  // namespace unscatter
