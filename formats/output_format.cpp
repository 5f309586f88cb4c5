#include "formats/output_format.h"

#include <mutex>

#include "core/common/error.h"
#include "formats/gcvf.h"
#include "formats/voxel_print.h"

namespace unscatter {
namespace {

namespace fs = std::filesystem;

// DIR/slices/<stem>_0001.png ...
class VoxelPrintSliceWriter : public SliceWriter {
 public:
  explicit VoxelPrintSliceWriter(const OutputTarget& target)
      : writer_(target.job_folder / "slices", target.stem, *target.profile, target.printer.nz,
                target.compression),
        target_(target) {
    fs::create_directories(target.job_folder / "slices");
  }
  void write(const MaterialSlice& slice) override { writer_.write(slice); }
  void finish(const std::vector<uint64_t>&) override {}
  nlohmann::json describe() const override {
    const PrinterProfile& p = *target_.profile;
    return {
        {"format", "voxelprint"},
        {"folder", "slices"},
        {"first", writer_.slice_path(0).filename().string()},
        {"count", target_.printer.nz},
        {"pixels_per_metre", {dpi_to_pixels_per_metre(p.dpi_x), dpi_to_pixels_per_metre(p.dpi_y)}}};
  }

 private:
  VoxelPrintWriter writer_;
  OutputTarget target_;
};

// DIR/<stem>.gcvf: slices are written as PNG files into a scratch folder while they arrive (in
// any order, from any thread), then zipped in order with ConfigFile.xml.
class GcvfSliceWriter : public SliceWriter {
 public:
  explicit GcvfSliceWriter(const OutputTarget& target)
      : target_(target), scratch_(target.job_folder / ".gcvf-layers") {
    fs::create_directories(scratch_);
  }
  void write(const MaterialSlice& slice) override {
    write_slice_png(layer_path(slice.index), slice, *target_.profile, target_.compression);
  }
  void finish(const std::vector<uint64_t>& material_voxels) override {
    std::vector<fs::path> layers;
    for (int k = 0; k < target_.printer.nz; ++k) layers.push_back(layer_path(k));
    write_gcvf_zip(zip_path(), gcvf_config_xml(*target_.profile, target_.printer, material_voxels),
                   layers);
    fs::remove_all(scratch_);
  }
  nlohmann::json describe() const override {
    return {{"format", "gcvf"},
            {"file", zip_path().filename().string()},
            {"count", target_.printer.nz}};
  }

 private:
  fs::path layer_path(int k) const { return scratch_ / ("layer_" + std::to_string(k) + ".png"); }
  fs::path zip_path() const { return target_.job_folder / (target_.stem + ".gcvf"); }
  OutputTarget target_;
  fs::path scratch_;
};

}  // namespace

const std::vector<OutputFormat>& output_formats() {
  static const std::vector<OutputFormat> formats = {
      {"voxelprint", "png", "Voxel Print PNG slice stack: DIR/slices/<stem>_0001.png ... (default)",
       [](const OutputTarget& t) { return std::make_unique<VoxelPrintSliceWriter>(t); }},
      {"gcvf", "gcvf", "GrabCAD voxel zip: DIR/<stem>.gcvf with layer_N.png and ConfigFile.xml",
       [](const OutputTarget& t) { return std::make_unique<GcvfSliceWriter>(t); }},
  };
  return formats;
}

const OutputFormat& find_output_format(const std::string& id) {
  std::string known;
  for (const OutputFormat& f : output_formats()) {
    if (f.id == id) return f;
    known += (known.empty() ? "" : ", ") + f.id;
  }
  throw Error("--format: unknown output format '" + id + "' (formats: " + known + ")");
}

}  // namespace unscatter
