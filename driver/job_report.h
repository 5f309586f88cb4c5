#pragma once
// The pictures and the page of a job's quality report (DESIGN section 5 "job report"): preview
// renders of the target, the direct and the printed solution side by side, per-pixel error
// maps in the same framing, cross-sections through the halftoned volume, written with
// formats/report_html.h into the job folder.
#include <filesystem>
#include <optional>

#include <nlohmann/json.hpp>

#include "core/job/evaluation.h"
#include "core/job/job.h"

namespace unscatter {

/// How the report's pictures are made.
struct ReportPictureOptions {
  int width = 192;            ///< preview size [px]
  std::uint64_t paths = 24;   ///< preview paths per pixel and channel
  double error_scale = 20.0;  ///< CIEDE2000 shown at full colour in the error maps
};

/// Renders the pictures and writes `dir`/report.html (and `dir`/previews/*.png). `direct` is
/// null for a direct-mode job (the printed solution is then the direct one); `figures` is the
/// report.json content the page shows.
void write_job_report_page(const std::filesystem::path& dir, JobState& job,
                           const PrinterProfile& profile, const SolutionEvaluation& printed,
                           const SolutionEvaluation* direct, const nlohmann::json& figures,
                           const ReportPictureOptions& options, Interrupter& interrupter);

}  // namespace unscatter
