#include "formats/report_html.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <system_error>

#include "core/common/error.h"
#include "formats/gltf_writer.h"
#include "formats/json_text.h"

namespace fs = std::filesystem;

namespace unscatter {
namespace {

// Images are shown at an integer multiple of their size up to this width, so that each texel
// stays a sharp square of equal size, and large images are shrunk to the maximum.
constexpr int kTargetDisplaySize = 384;
constexpr int kMaxDisplaySize = 512;

/// `text` safe inside HTML element content and double- or single-quoted attributes.
std::string escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

/// Standard base64 (RFC 4648, with padding), as data: URIs want it.
std::string base64(const std::vector<uint8_t>& bytes) {
  static const char* const kAlphabet =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const uint32_t v = uint32_t(bytes[i]) << 16 | uint32_t(bytes[i + 1]) << 8 | bytes[i + 2];
    out += kAlphabet[v >> 18 & 63];
    out += kAlphabet[v >> 12 & 63];
    out += kAlphabet[v >> 6 & 63];
    out += kAlphabet[v & 63];
  }
  if (i + 1 == bytes.size()) {
    const uint32_t v = uint32_t(bytes[i]) << 16;
    out += kAlphabet[v >> 18 & 63];
    out += kAlphabet[v >> 12 & 63];
    out += "==";
  } else if (i + 2 == bytes.size()) {
    const uint32_t v = uint32_t(bytes[i]) << 16 | uint32_t(bytes[i + 1]) << 8;
    out += kAlphabet[v >> 18 & 63];
    out += kAlphabet[v >> 12 & 63];
    out += kAlphabet[v >> 6 & 63];
    out += '=';
  }
  return out;
}

/// A number as text independent of the C locale (SVG coordinates need a '.' separator).
std::string number(double v, std::chars_format format, int precision) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, v, format, precision);
  return std::string(buffer, result.ptr);
}
std::string coord(double v) {
  return number(v, std::chars_format::fixed, 1);
}
std::string label_number(double v) {
  return number(v, std::chars_format::general, 4);
}

/// The on-page size of an image: see kTargetDisplaySize.
std::pair<int, int> display_size(const RgbImage& image) {
  const int longest = std::max(image.width, image.height);
  const int factor = std::max(1, kTargetDisplaySize / longest);
  if (longest * factor <= kMaxDisplaySize) return {image.width * factor, image.height * factor};
  const double shrink = double(kMaxDisplaySize) / longest;
  return {std::max(1, int(std::lround(image.width * shrink))),
          std::max(1, int(std::lround(image.height * shrink)))};
}

/// The path an image is written to; refuses paths that would leave the job folder.
fs::path image_path(const fs::path& dir, const ReportImage& image) {
  const fs::path relative(image.file);
  bool inside = !image.file.empty() && relative.is_relative() && !relative.has_root_name();
  for (const fs::path& part : relative)
    if (part == "..") inside = false;
  if (!inside)
    throw OutputError((dir / relative).string() + ": report image \"" + image.title +
                      "\" needs a relative file name inside the job folder");
  return dir / relative;
}

void write_bytes(const fs::path& path, const std::string& bytes) {
  std::error_code ec;
  if (path.has_parent_path()) {
    fs::create_directories(path.parent_path(), ec);
    if (ec)
      throw OutputError(path.parent_path().string() + ": cannot create folder: " + ec.message());
  }
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw OutputError(path.string() + ": cannot create file");
  out.write(bytes.data(), std::streamsize(bytes.size()));
  out.flush();
  if (!out) throw OutputError(path.string() + ": writing failed (disk full?)");
}

const char* const kStyle = R"css(
:root { --fg: #1d232a; --dim: #5b6672; --line: #d8dee4; --accent: #0b6bcb; }
* { box-sizing: border-box; }
body { margin: 0; color: var(--fg); background: #f3f5f7;
  font: 15px/1.5 system-ui, -apple-system, "Segoe UI", Roboto, "Helvetica Neue", Arial, sans-serif; }
header { background: #1d232a; color: #fff; padding: 18px 32px; }
header h1 { margin: 0; font-size: 21px; font-weight: 600; overflow-wrap: anywhere; }
header p { margin: 2px 0 0; color: #aeb8c2; font-size: 13px; }
main { max-width: 1320px; margin: 0 auto; padding: 24px 32px 40px; }
section { background: #fff; border: 1px solid var(--line); border-radius: 8px;
  padding: 16px 20px; margin: 0 0 20px; }
h2 { font-size: 17px; margin: 0 0 12px; }
h3 { font-size: 13px; margin: 18px 0 8px; color: var(--dim); text-transform: uppercase;
  letter-spacing: .05em; }
h2 + h3 { margin-top: 0; }
table.figures { border-collapse: collapse; }
table.figures th, table.figures td { text-align: left; vertical-align: top; padding: 6px 28px 6px 0;
  border-bottom: 1px solid var(--line); }
table.figures tr:last-child th, table.figures tr:last-child td { border-bottom: 0; }
table.figures th { font-weight: 500; }
table.figures td { font-weight: 600; font-variant-numeric: tabular-nums; }
.row { display: flex; flex-wrap: wrap; gap: 20px; align-items: flex-start; }
figure { margin: 0; max-width: 100%; }
figure img { display: block; width: 100%; height: auto; image-rendering: pixelated;
  border: 1px solid var(--line); background: #fff; }
figcaption { font-size: 13px; color: var(--dim); margin-top: 6px; }
figcaption strong { display: block; color: var(--fg); font-weight: 600; }
figcaption .size { display: block; font-size: 12px; }
svg.chart { display: block; max-width: 100%; height: auto; }
svg.chart .grid { stroke: #e6eaee; }
svg.chart .axis { stroke: #8b96a1; }
svg.chart polyline { fill: none; stroke: var(--accent); stroke-width: 2; }
svg.chart circle { fill: var(--accent); }
svg.chart text { font-size: 11px; fill: var(--dim); }
.note { color: var(--dim); font-size: 13px; margin: 8px 0 0; }
dl { display: grid; grid-template-columns: max-content 1fr; gap: 4px 24px; margin: 0; }
dt { color: var(--dim); }
dd { margin: 0; font-family: ui-monospace, "DejaVu Sans Mono", Menlo, Consolas, monospace;
  font-size: 13px; overflow-wrap: anywhere; }
pre { margin: 0; padding: 8px 12px; background: #f6f8fa; border-radius: 6px; overflow: auto;
  font-size: 12.5px; }
details { margin-top: 14px; }
summary { cursor: pointer; color: var(--dim); font-size: 13px; margin-bottom: 6px; }
@media print { body { background: #fff; } section { break-inside: avoid; } }
)css";

// Counts the images the browser could decode, for the headless-browser test and for anyone
// checking a report by script; it runs after `load`, when every image has either decoded or
// failed.
const char* const kScript = R"js(
window.addEventListener("load", function () {
  var images = document.images, loaded = 0;
  for (var i = 0; i < images.length; ++i)
    if (images[i].complete && images[i].naturalWidth > 0) ++loaded;
  document.body.dataset.imagesLoaded = loaded + "/" + images.length;
});
)js";

void append_figures(std::string& html, const std::vector<ReportFigure>& figures) {
  if (figures.empty()) return;
  html += "<section id=\"figures\">\n<h2>Figures</h2>\n<table class=\"figures\"><tbody>\n";
  for (const ReportFigure& f : figures)
    html +=
        "<tr><th scope=\"row\">" + escape(f.label) + "</th><td>" + escape(f.value) + "</td></tr>\n";
  html += "</tbody></table>\n</section>\n";
}

/// One <figure>; `png` is the image's file bytes.
void append_image(std::string& html, const ReportImage& image, const std::vector<uint8_t>& png) {
  const auto [width, height] = display_size(image.image);
  html += "<figure style=\"width:" + std::to_string(width) + "px\">";
  html += "<a href=\"" + escape(url_path(image.file)) + "\">";
  html += "<img src=\"data:image/png;base64," + base64(png) + "\" width=\"" +
          std::to_string(width) + "\" height=\"" + std::to_string(height) + "\" alt=\"" +
          escape(image.title) + "\"></a>\n<figcaption>";
  if (!image.title.empty()) html += "<strong>" + escape(image.title) + "</strong>";
  if (!image.caption.empty()) html += escape(image.caption) + " ";
  html += "<span class=\"size\">" + std::to_string(image.image.width) + " &times; " +
          std::to_string(image.image.height) + " px, " + escape(image.file) +
          "</span></figcaption></figure>\n";
}

void append_images(std::string& html, const ReportPage& page,
                   const std::vector<std::vector<uint8_t>>& pngs) {
  if (page.images.empty()) return;
  const auto group_of = [&](size_t i) {
    return i < page.image_groups.size() ? page.image_groups[i] : std::string();
  };
  // Groups in the order of their first image, so that a group is one row even when the
  // caller added its images apart.
  std::vector<std::string> groups;
  for (size_t i = 0; i < page.images.size(); ++i)
    if (std::find(groups.begin(), groups.end(), group_of(i)) == groups.end())
      groups.push_back(group_of(i));
  html += "<section id=\"images\">\n<h2>Images</h2>\n";
  for (const std::string& group : groups) {
    if (!group.empty()) html += "<h3>" + escape(group) + "</h3>\n";
    html += "<div class=\"row\">\n";
    for (size_t i = 0; i < page.images.size(); ++i)
      if (group_of(i) == group) append_image(html, page.images[i], pngs[i]);
    html += "</div>\n";
  }
  html += "</section>\n";
}

/// A step of 1, 2 or 5 times a power of ten giving about `count` intervals over `span`.
double nice_step(double span, int count) {
  const double raw = span / count;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  const double n = raw / magnitude;
  return (n <= 1 ? 1 : n <= 2 ? 2 : n <= 5 ? 5 : 10) * magnitude;
}

void append_chart(std::string& html, const std::vector<double>& values) {
  std::vector<size_t> finite;
  for (size_t i = 0; i < values.size(); ++i)
    if (std::isfinite(values[i])) finite.push_back(i);
  if (finite.empty()) return;
  html += "<section id=\"iterations\">\n<h2>Mean CIEDE2000 per iteration</h2>\n";
  const double first = values[finite.front()], last = values[finite.back()];
  if (finite.size() >= 2) {
    constexpr double kWidth = 560, kHeight = 220;
    constexpr double kLeft = 48, kRight = 16, kTop = 12, kBottom = 40;
    double lo = 0, hi = 0;  // the axis starts at 0: a colour difference has no other origin
    for (const size_t i : finite) {
      lo = std::min(lo, values[i]);
      hi = std::max(hi, values[i]);
    }
    if (hi - lo <= 0) hi = lo + 1;
    const double step = nice_step(hi - lo, 4);
    lo = std::floor(lo / step) * step;
    hi = std::ceil(hi / step) * step;
    const double plot_w = kWidth - kLeft - kRight, plot_h = kHeight - kTop - kBottom;
    const size_t n = values.size();
    const auto x_of = [&](size_t i) { return kLeft + plot_w * double(i) / double(n - 1); };
    const auto y_of = [&](double v) { return kTop + plot_h * (hi - v) / (hi - lo); };

    html += "<svg class=\"chart\" viewBox=\"0 0 " + coord(kWidth) + " " + coord(kHeight) +
            "\" width=\"" + coord(kWidth) + "\" height=\"" + coord(kHeight) +
            "\" role=\"img\" aria-label=\"mean CIEDE2000 per iteration\">\n";
    // Ticks by count rather than by adding `step` up, which would drift past `hi`.
    const long ticks = std::lround((hi - lo) / step);
    for (long t = 0; t <= ticks; ++t) {
      const double v = lo + double(t) * step;
      const std::string y = coord(y_of(v));
      html += "<line class=\"grid\" x1=\"" + coord(kLeft) + "\" x2=\"" + coord(kWidth - kRight) +
              "\" y1=\"" + y + "\" y2=\"" + y + "\"/>";
      html += "<text x=\"" + coord(kLeft - 6) + "\" y=\"" + y +
              "\" text-anchor=\"end\" dominant-baseline=\"middle\">" +
              label_number(std::abs(v) < step * 1e-9 ? 0.0 : v) + "</text>\n";
    }
    // Label every iteration while they fit, else about ten of them.
    const size_t every = std::max<size_t>(1, (n + 9) / 10);
    for (size_t i = 0; i < n; i += every)
      html += "<text x=\"" + coord(x_of(i)) + "\" y=\"" + coord(kHeight - kBottom + 16) +
              "\" text-anchor=\"middle\">" + std::to_string(i + 1) + "</text>";
    html += "\n<text x=\"" + coord(kLeft + plot_w / 2) + "\" y=\"" + coord(kHeight - 4) +
            "\" text-anchor=\"middle\">iteration</text>\n";
    html += "<line class=\"axis\" x1=\"" + coord(kLeft) + "\" x2=\"" + coord(kLeft) + "\" y1=\"" +
            coord(kTop) + "\" y2=\"" + coord(kTop + plot_h) + "\"/><line class=\"axis\" x1=\"" +
            coord(kLeft) + "\" x2=\"" + coord(kWidth - kRight) + "\" y1=\"" + coord(kTop + plot_h) +
            "\" y2=\"" + coord(kTop + plot_h) + "\"/>\n<polyline points=\"";
    for (const size_t i : finite) html += coord(x_of(i)) + "," + coord(y_of(values[i])) + " ";
    html += "\"/>\n";
    for (const size_t i : finite)
      html += "<circle cx=\"" + coord(x_of(i)) + "\" cy=\"" + coord(y_of(values[i])) +
              "\" r=\"3\"><title>iteration " + std::to_string(i + 1) + ": " +
              label_number(values[i]) + "</title></circle>\n";
    html += "</svg>\n";
  }
  html += "<p class=\"note\">" + std::to_string(values.size()) +
          (values.size() == 1 ? " iteration" : " iterations") + ": " + label_number(first);
  if (finite.size() >= 2) html += " &rarr; " + label_number(last);
  html += "</p>\n</section>\n";
}

void append_settings(std::string& html, const nlohmann::json& settings) {
  if (settings.is_null()) return;
  html += "<section id=\"settings\">\n<h2>Settings</h2>\n";
  if (settings.is_object() && !settings.empty()) {
    html += "<dl>\n";
    for (const auto& [key, value] : settings.items()) {
      html += "<dt>" + escape(key) + "</dt><dd>";
      if (value.is_string())
        html += escape(value.get<std::string>());
      else if (value.is_structured() && json_text(value).size() > 60)
        html += "<pre>" + escape(json_text(value, 2)) + "</pre>";
      else
        html += escape(json_text(value));
      html += "</dd>\n";
    }
    html += "</dl>\n<details><summary>as JSON</summary><pre>" + escape(json_text(settings, 2)) +
            "</pre></details>\n";
  } else {
    html += "<pre>" + escape(json_text(settings, 2)) + "</pre>\n";
  }
  html += "</section>\n";
}

}  // namespace

std::string url_path(const std::string& path) {
  static const char* const kHex = "0123456789ABCDEF";
  std::string out;
  for (const char c : path) {
    const auto u = static_cast<unsigned char>(c);
    if ((u >= 'a' && u <= 'z') || (u >= 'A' && u <= 'Z') || (u >= '0' && u <= '9') || u == '-' ||
        u == '_' || u == '.' || u == '~' || u == '/') {
      out += c;
    } else {
      out += '%';
      out += kHex[u >> 4];
      out += kHex[u & 15];
    }
  }
  return out;
}

void write_report_html(const fs::path& dir, const ReportPage& page) {
  // Encode (and check) every image before writing anything, so that a bad image leaves no
  // half-written report behind.
  std::vector<std::vector<uint8_t>> pngs;
  std::vector<fs::path> paths;
  for (const ReportImage& image : page.images) {
    paths.push_back(image_path(dir, image));
    try {
      pngs.push_back(encode_png(image.image));
    } catch (const OutputError& e) {
      throw OutputError(paths.back().string() + ": " + e.what());
    }
  }
  for (size_t i = 0; i < pngs.size(); ++i)
    write_bytes(paths[i], std::string(pngs[i].begin(), pngs[i].end()));

  const std::string title = page.title.empty() ? "unscatter report" : page.title;
  std::string html;
  html += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  html += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  // The policy makes "self-contained" hold in the browser too: any external reference would be
  // blocked and show as broken, instead of silently working online and failing offline.
  html +=
      "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; img-src data:; "
      "style-src 'unsafe-inline'; script-src 'unsafe-inline'\">\n";
  html += "<meta name=\"generator\" content=\"unscatter\">\n";
  html += "<title>" + escape(title) + "</title>\n<style>" + kStyle + "</style>\n</head>\n<body>\n";
  html += "<header><h1>" + escape(title) + "</h1><p>unscatter job report</p></header>\n<main>\n";
  append_figures(html, page.figures);
  append_images(html, page, pngs);
  append_chart(html, page.iteration_mean_de2000);
  append_settings(html, page.settings);
  html += "</main>\n<script>" + std::string(kScript) + "</script>\n</body>\n</html>\n";
  write_bytes(dir / "report.html", html);
}

}  // namespace unscatter
