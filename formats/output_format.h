#pragma once
// Output formats in a registry (id, extension, description, writer factory), in the style of
// PrusaSlicer's: a job hands its halftoned slices to the writer of the format the user picked.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/halftone/printer_slices.h"
#include "core/profile/printer_profile.h"
#include "formats/png_image.h"

namespace unscatter {

/// Where and what a writer writes.
struct OutputTarget {
  std::filesystem::path job_folder;  ///< the (partial) job folder; writers put files inside it
  std::string stem;                  ///< the model file's name without extension
  const PrinterProfile* profile = nullptr;
  PrinterGrid printer;
  PngCompression compression = PngCompression::Runs;  ///< how slice PNGs are deflated
};

/// Receives the slices of one job and writes them in one format.
class SliceWriter {
 public:
  virtual ~SliceWriter() = default;
  /// Writes one slice; called from worker threads, concurrently for distinct slices.
  virtual void write(const MaterialSlice& slice) = 0;
  /// Completes the output after the last slice; `material_voxels` counts voxels per material.
  virtual void finish(const std::vector<uint64_t>& material_voxels) = 0;
  /// What was written, for the job manifest (paths relative to the job folder).
  virtual nlohmann::json describe() const = 0;
};

/// One registered format.
struct OutputFormat {
  std::string id;           ///< e.g. "voxelprint"
  std::string extension;    ///< of the main output ("png" for a folder of slices)
  std::string description;  ///< one line for `unscatter formats`
  std::function<std::unique_ptr<SliceWriter>(const OutputTarget&)> create;
};

/// Every format, the default ("voxelprint") first.
const std::vector<OutputFormat>& output_formats();
/// The format with this id; throws Error listing the known ids when there is none.
const OutputFormat& find_output_format(const std::string& id);

}  // namespace unscatter
