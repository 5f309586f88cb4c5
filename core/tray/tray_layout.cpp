#include "core/tray/tray_layout.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numeric>

#include "core/common/error.h"

namespace unscatter {
namespace {

std::string box_text(const TrayFootprint& part, const TrayOffset& at, const PrinterProfile& p) {
  char text[160];
  std::snprintf(text, sizeof text, "%.1f x %.1f mm at (%.1f, %.1f) mm", part.nx * p.pitch_x_mm(),
                part.ny * p.pitch_y_mm(), at.x * p.pitch_x_mm(), at.y * p.pitch_y_mm());
  return text;
}

}  // namespace

TrayArea tray_area(const PrinterProfile& profile) {
  // A tiny tolerance keeps an exact multiple of the pitch from losing a voxel to rounding.
  return {int(std::floor(profile.tray_mm[0] / profile.pitch_x_mm() + 1e-6)),
          int(std::floor(profile.tray_mm[1] / profile.pitch_y_mm() + 1e-6))};
}

TrayOffset tray_offset_from_mm(double x_mm, double y_mm, const PrinterProfile& profile) {
  // Far past any tray: refused before the cast to int could wrap.
  if (!(std::fabs(x_mm) < 1e6 && std::fabs(y_mm) < 1e6))
    throw InputError("tray position must be finite millimetres within a kilometre of the tray");
  return {int(std::lround(x_mm / profile.pitch_x_mm())),
          int(std::lround(y_mm / profile.pitch_y_mm()))};
}

std::array<double, 2> tray_offset_mm(const TrayOffset& offset, const PrinterProfile& profile) {
  return {offset.x * profile.pitch_x_mm(), offset.y * profile.pitch_y_mm()};
}

std::vector<TrayOffset> arrange_on_tray(const std::vector<TrayFootprint>& parts,
                                        const PrinterProfile& profile, double gap_mm) {
  if (!(gap_mm >= 0.0) || !std::isfinite(gap_mm))
    throw InputError("--gap-mm: must be a non-negative length");
  const TrayArea tray = tray_area(profile);
  const int gap_x = int(std::ceil(gap_mm / profile.pitch_x_mm() - 1e-6));
  const int gap_y = int(std::ceil(gap_mm / profile.pitch_y_mm() - 1e-6));
  // Shelf packing, deepest first: each shelf is as deep as its first part, so sorting by depth
  // wastes the least between shelves. Stable: equal parts keep the order they were given in.
  std::vector<size_t> order(parts.size());
  std::iota(order.begin(), order.end(), size_t(0));
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return parts[a].ny > parts[b].ny; });
  std::vector<TrayOffset> offsets(parts.size());
  int x = gap_x, shelf_y = gap_y, shelf_depth = 0;
  for (size_t i : order) {
    const TrayFootprint& part = parts[i];
    if (shelf_depth > 0 && x + part.nx + gap_x > tray.nx) {
      shelf_y += shelf_depth + gap_y;
      x = gap_x;
      shelf_depth = 0;
    }
    if (x + part.nx + gap_x > tray.nx || shelf_y + part.ny + gap_y > tray.ny)
      throw InputError(part.name + ": does not fit on the tray of " + profile.id + " (" +
                       std::to_string(int(profile.tray_mm[0])) + " x " +
                       std::to_string(int(profile.tray_mm[1])) +
                       " mm) beside the parts placed before it " +
                       "(deeper ones first), with a gap of " + std::to_string(gap_mm) + " mm");
    offsets[i] = {x, shelf_y};
    x += part.nx + gap_x;
    shelf_depth = std::max(shelf_depth, part.ny);
  }
  return offsets;
}

void check_tray_layout(const std::vector<TrayFootprint>& parts,
                       const std::vector<TrayOffset>& offsets, const PrinterProfile& profile) {
  if (parts.size() != offsets.size()) throw Error("check_tray_layout: one offset per part");
  const TrayArea tray = tray_area(profile);
  for (size_t i = 0; i < parts.size(); ++i) {
    const TrayFootprint& a = parts[i];
    const TrayOffset& at = offsets[i];
    if (at.x < 0 || at.y < 0 || int64_t(at.x) + a.nx > tray.nx || int64_t(at.y) + a.ny > tray.ny)
      throw InputError(a.name + ": leaves the tray of " + profile.id + " (" +
                       std::to_string(int(profile.tray_mm[0])) + " x " +
                       std::to_string(int(profile.tray_mm[1])) + " mm): its box is " +
                       box_text(a, at, profile));
    for (size_t j = 0; j < i; ++j) {
      const TrayFootprint& b = parts[j];
      const TrayOffset& bt = offsets[j];
      const bool apart = int64_t(at.x) + a.nx <= bt.x || int64_t(bt.x) + b.nx <= at.x ||
                         int64_t(at.y) + a.ny <= bt.y || int64_t(bt.y) + b.ny <= at.y;
      if (!apart)
        throw InputError(a.name + " overlaps " + b.name + ": boxes (clear coat included) " +
                         box_text(a, at, profile) + " and " + box_text(b, bt, profile));
    }
  }
}

PrinterGrid tray_printer_grid(const std::vector<PrinterGrid>& parts,
                              const std::vector<TrayOffset>& offsets) {
  if (parts.empty() || parts.size() != offsets.size())
    throw Error("tray_printer_grid: one offset per part, at least one part");
  PrinterGrid tray = parts.front();
  tray.nx = tray.ny = tray.nz = tray.object_slices = 0;
  for (size_t i = 0; i < parts.size(); ++i) {
    tray.nx = std::max(tray.nx, offsets[i].x + parts[i].nx);
    tray.ny = std::max(tray.ny, offsets[i].y + parts[i].ny);
    tray.nz = std::max(tray.nz, parts[i].nz);
    tray.object_slices = std::max(tray.object_slices, parts[i].object_slices);
  }
  return tray;
}

}  // namespace unscatter
