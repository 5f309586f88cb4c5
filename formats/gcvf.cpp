#include "formats/gcvf.h"

#include <zip.h>

#include <sstream>

#include "core/common/error.h"

namespace unscatter {

std::string gcvf_config_xml(const PrinterProfile& profile, const PrinterGrid& printer,
                            const std::vector<uint64_t>& material_voxels) {
  std::ostringstream xml;
  xml << "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<GCVF>\n  <Version>2</Version>\n"
      << "  <Resolution>\n    <XDpi>" << int(profile.dpi_x + 0.5) << "</XDpi>\n    <YDpi>"
      << int(profile.dpi_y + 0.5) << "</YDpi>\n    <SliceThicknessNanoMeter>"
      << int(profile.layer_mm * 1e6 + 0.5) << "</SliceThicknessNanoMeter>\n  </Resolution>\n"
      << "  <SliceDimensions>\n    <SliceWidth>" << printer.nx << "</SliceWidth>\n    <SliceHeight>"
      << printer.ny << "</SliceHeight>\n  </SliceDimensions>\n"
      << "  <SliceRange>\n    <StartIndex>0</StartIndex>\n    <NumberOfSlices>" << printer.nz
      << "</NumberOfSlices>\n  </SliceRange>\n  <BitDepth>4</BitDepth>\n"
      << "  <MaxNumberOfColors>" << profile.max_colors_per_slice << "</MaxNumberOfColors>\n"
      << "  <DataSemantics>Materials</DataSemantics>\n  <CreationMode>MODEL_ONLY</CreationMode>\n"
      << "  <ImageFilePrefix>layer_</ImageFilePrefix>\n  <MaterialList>\n"
      << "    <BackGroundMaterialRGBA>0 0 0 255</BackGroundMaterialRGBA>\n";
  for (size_t m = 0; m < profile.materials.size(); ++m) {
    const Material& material = profile.materials[m];
    xml << "    <Material>\n      <Name>" << material.name << "</Name>\n      <RGBA>"
        << int(material.label[0]) << ' ' << int(material.label[1]) << ' ' << int(material.label[2])
        << " 255</RGBA>\n      <VoxelCount>"
        << (m < material_voxels.size() ? material_voxels[m] : 0)
        << "</VoxelCount>\n    </Material>\n";
  }
  xml << "  </MaterialList>\n</GCVF>\n";
  return xml.str();
}

void write_gcvf_zip(const std::filesystem::path& zip_path, const std::string& config_xml,
                    const std::vector<std::filesystem::path>& layers) {
  std::filesystem::path temporary = zip_path;
  temporary += ".tmp";
  std::filesystem::remove(temporary);
  int error = 0;
  zip_t* archive = zip_open(temporary.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &error);
  if (!archive)
    throw OutputError(zip_path.string() + ": cannot create zip (libzip error " +
                      std::to_string(error) + ")");
  auto fail = [&](const std::string& what) {
    const std::string message = zip_path.string() + ": " + what + ": " + zip_strerror(archive);
    zip_discard(archive);
    std::filesystem::remove(temporary);
    throw OutputError(message);
  };
  // The XML buffer must outlive zip_close, which reads the sources.
  zip_source_t* xml = zip_source_buffer(archive, config_xml.data(), config_xml.size(), 0);
  if (!xml || zip_file_add(archive, "ConfigFile.xml", xml, ZIP_FL_ENC_UTF_8) < 0) {
    if (xml) zip_source_free(xml);
    fail("adding ConfigFile.xml");
  }
  for (size_t k = 0; k < layers.size(); ++k) {
    zip_source_t* png = zip_source_file(archive, layers[k].c_str(), 0, -1);
    const std::string name = "layer_" + std::to_string(k) + ".png";
    zip_int64_t index = png ? zip_file_add(archive, name.c_str(), png, ZIP_FL_ENC_UTF_8) : -1;
    if (index < 0) {
      if (png) zip_source_free(png);
      fail("adding " + name);
    }
    // PNG data is already deflated: store it.
    zip_set_file_compression(archive, zip_uint64_t(index), ZIP_CM_STORE, 0);
  }
  if (zip_close(archive) != 0) fail("writing");
  std::filesystem::rename(temporary, zip_path);
}

}  // namespace unscatter
