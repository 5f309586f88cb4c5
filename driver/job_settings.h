#pragma once
// The one way a job's settings are built: from the ABI's settings struct, whether a host filled
// it (unscatter print, a slicer) or the unscatter host rebuilds a job for predict and preview.
#include "core/job/job.h"
#include "unscatter/driver_abi.h"

namespace unscatter {

/// The core's job settings from the ABI's (zero fields: the defaults). Throws InputError for a
/// mode that does not exist or a value out of range.
JobSettings job_settings_from_abi(const unscatter_job_settings& settings);

}  // namespace unscatter
