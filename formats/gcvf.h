#pragma once
// The .gcvf variant of the slice stack (DESIGN section 5): a zip of layer_0.png ...
// layer_{N-1}.png (the same pixels as the Voxel Print stack) and ConfigFile.xml.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/halftone/printer_slices.h"
#include "core/profile/printer_profile.h"

namespace unscatter {

/// ConfigFile.xml for a stack of `printer` slices with the given voxel counts per material.
std::string gcvf_config_xml(const PrinterProfile& profile, const PrinterGrid& printer,
                            const std::vector<uint64_t>& material_voxels);

/// Zips `config_xml` and the PNG files `layers` (in order, named layer_0.png ...) into `zip_path`
/// (written to a temporary name and renamed). Throws OutputError naming the file on failure.
void write_gcvf_zip(const std::filesystem::path& zip_path, const std::string& config_xml,
                    const std::vector<std::filesystem::path>& layers);

}  // namespace unscatter
