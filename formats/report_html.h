#pragma once
// The job report page (DESIGN section 5): DIR/report.html, self-contained so that it can be
// mailed, archived or opened offline years later: no external resources, images embedded as
// data: URIs (and written beside it as PNG files for other tools), inline CSS and SVG.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "formats/png_image.h"

namespace unscatter {

/// One figure of the report: a label ("mean CIEDE2000, compensated") and its value as text.
struct ReportFigure {
  std::string label;
  std::string value;
};

/// One image of the report; `file` is where it is also written, relative to the job folder
/// (e.g. "previews/compensated.png").
struct ReportImage {
  std::string title;
  std::string caption;
  std::string file;
  RgbImage image;
};

/// What the page shows.
struct ReportPage {
  std::string title;                      ///< e.g. "unscatter report: Duck.glb (compensate)"
  std::vector<ReportFigure> figures;      ///< the table of figures, in order
  std::vector<ReportImage> images;        ///< shown in order; images with the same `group` string
                                          ///< side by side
  std::vector<std::string> image_groups;  ///< parallel to images: group name per image
                                          ///< ("renders", "error maps", "cross-sections");
                                          ///< empty strings ok
  std::vector<double> iteration_mean_de2000;  ///< the loop's per-iteration mean CIEDE2000 (may
                                              ///< be empty)
  nlohmann::json settings;  ///< the job's settings, shown as a definition list / preformatted JSON
};

/// A file path as a URL path: unreserved characters and '/' kept, everything else
/// percent-encoded (a '#' or '?' in a file name would otherwise cut a link short).
std::string url_path(const std::string& path);

/// Writes every image to dir/<file> (PNG, creating folders) and dir/report.html, a self-contained
/// page (no external resources: images embedded as data: URIs as well as written beside it,
/// inline CSS, a small inline SVG line chart of iteration_mean_de2000 when it has 2+ values,
/// every text HTML-escaped). Each group is one row, the groups in the order of their first
/// image; a missing image_groups entry counts as the empty group (a row without heading).
/// Throws OutputError naming the file on failure (also for an empty image, or a `file` that is
/// empty, absolute or leaves `dir` through "..").
void write_report_html(const std::filesystem::path& dir, const ReportPage& page);

}  // namespace unscatter
