#pragma once
// JPEG marker segments (ITU T.81 annex B), walked to keep a texture's metadata away from
// OpenImageIO: its 2.4 reader trusts the length fields inside an APP13 (IPTC) segment and
// reads past the buffer libjpeg saved it in (found by tests/fuzz, fuzz_texture).
#include <string>
#include <string_view>

namespace unscatter {

/// `jpeg` without its metadata segments: APP1 to APP13 and APP15 (Exif, XMP, ICC, IPTC ...)
/// and comments (COM), each dropped whole. What a decoder needs stays byte for byte: the
/// tables, the frame, APP0 (JFIF) and APP14 (Adobe colour transform), and everything from the
/// first start-of-scan on. Bytes between segments that are not a marker are dropped (libjpeg
/// skips them too), and a metadata segment that runs past the end ends the copy there, so the
/// decoder reports the file as truncated. Input that is not a JPEG comes back unchanged.
std::string jpeg_without_metadata(std::string_view jpeg);

}  // namespace unscatter
