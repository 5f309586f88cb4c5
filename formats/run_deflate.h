#pragma once
// Deflate streams (RFC 1951) built from runs instead of searched for: the caller says which
// bytes are literals and where the previous pixel repeats, so the encoder's cost follows the
// runs, not the bytes. Slice PNGs are mostly long runs of a few label colours.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace unscatter {

/// Collects literals and pixel repeats, then writes them as one deflate block whose Huffman
/// codes are built from the counts (a dynamic block, RFC 1951 section 3.2.7).
class RunDeflater {
 public:
  /// One byte as itself.
  void literal(uint8_t value);
  /// `length` bytes (a multiple of 3, each at least 3 bytes after the stream's start) that
  /// repeat the 3-byte pixel before them.
  void repeat_pixel(size_t length);
  /// Tokens so far; a range of them can be appended again with append_copy.
  size_t tokens() const { return tokens_.size(); }
  /// Appends tokens [begin, end) again (a row that repeats an earlier one).
  void append_copy(size_t begin, size_t end);
  /// The raw deflate data of everything added (no zlib header or checksum).
  std::vector<uint8_t> finish() const;

 private:
  // symbol (0-255 literal, 257-285 match length) | extra bits << 9; matches are at distance 3.
  std::vector<uint32_t> tokens_;
};

/// The zlib stream's Adler-32 checksum (RFC 1950) of bytes given as runs: a run of one 3-byte
/// pixel repeated n times costs O(1), not 3n byte steps.
class Adler32 {
 public:
  /// Bytes as they are.
  void add(const uint8_t* bytes, size_t count);
  /// `pixel` (3 bytes) `count` times.
  void add_repeated_pixel(const uint8_t* pixel, size_t count);
  uint32_t value() const { return uint32_t(b_ << 16 | a_); }

 private:
  uint64_t a_ = 1, b_ = 0;  // both kept below the modulus 65521
};

/// Huffman code lengths for `frequency` (0: symbol unused), none longer than `limit`; at least
/// two symbols must be used, so that the code is complete.
std::vector<uint8_t> huffman_code_lengths(const std::vector<uint64_t>& frequency, int limit);

}  // namespace unscatter
