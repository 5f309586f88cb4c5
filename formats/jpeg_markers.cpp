#include "formats/jpeg_markers.h"

#include <cstddef>

namespace unscatter {

namespace {

constexpr unsigned char kSoi = 0xD8, kEoi = 0xD9, kSos = 0xDA, kApp0 = 0xE0, kApp14 = 0xEE,
                        kCom = 0xFE;

// Markers with no length field after them: TEM and the restart markers RST0..RST7.
bool is_standalone(unsigned char marker) {
  return marker == 0x01 || (marker >= 0xD0 && marker <= 0xD7);
}

bool is_metadata(unsigned char marker) {
  return (marker > kApp0 && marker <= 0xEF && marker != kApp14) || marker == kCom;
}

}  // namespace

std::string jpeg_without_metadata(std::string_view jpeg) {
  auto byte = [&](size_t i) { return static_cast<unsigned char>(jpeg[i]); };
  if (jpeg.size() < 2 || byte(0) != 0xFF || byte(1) != kSoi) return std::string(jpeg);
  std::string out(jpeg.substr(0, 2));
  size_t at = 2;
  while (at < jpeg.size()) {
    if (byte(at) != 0xFF) {  // not a marker: skipped, as libjpeg does with a warning
      ++at;
      continue;
    }
    size_t marker_at = at;
    while (at < jpeg.size() && byte(at) == 0xFF) ++at;  // fill bytes
    if (at == jpeg.size()) break;
    const unsigned char marker = byte(at++);
    if (marker == 0x00) continue;  // a stuffed 0xFF00 outside a scan: not a marker
    if (marker == kSos || marker == kEoi) {
      out.append(jpeg.substr(marker_at));
      break;
    }
    if (is_standalone(marker) || marker == kSoi) {
      out.append(jpeg.substr(marker_at, at - marker_at));
      continue;
    }
    // Segment length: two bytes, big-endian, counting themselves.
    const size_t length = at + 2 <= jpeg.size() ? size_t(byte(at)) << 8 | byte(at + 1) : 0;
    const size_t end = at + length;
    if (is_metadata(marker)) {
      if (length < 2 || end > jpeg.size()) break;
      at = end;
      continue;
    }
    if (length < 2 || end > jpeg.size()) {  // broken table or frame: the decoder's to report
      out.append(jpeg.substr(marker_at));
      break;
    }
    out.append(jpeg.substr(marker_at, end - marker_at));
    at = end;
  }
  return out;
}

}  // namespace unscatter
