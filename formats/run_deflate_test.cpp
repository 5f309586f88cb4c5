// RunDeflater: zlib's own inflate reads back exactly the bytes that were described (literals,
// pixel repeats, copied token ranges), and the Huffman code lengths respect their limit.
#include "formats/run_deflate.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include <cmath>
#include <random>
#include <stdexcept>

namespace unscatter {
namespace {

// Raw inflate (no zlib header) of `deflated`, which must end the stream.
std::vector<uint8_t> inflate_raw(const std::vector<uint8_t>& deflated, size_t expected_size) {
  z_stream z{};
  if (inflateInit2(&z, -15) != Z_OK) throw std::runtime_error("inflateInit2");
  std::vector<uint8_t> out(expected_size + 16);
  z.next_in = const_cast<Bytef*>(deflated.data());
  z.avail_in = uInt(deflated.size());
  z.next_out = out.data();
  z.avail_out = uInt(out.size());
  const int status = inflate(&z, Z_FINISH);
  out.resize(out.size() - z.avail_out);
  inflateEnd(&z);
  EXPECT_EQ(status, Z_STREAM_END) << (z.msg ? z.msg : "");
  return out;
}

// Rows of pixels as runs, some rows repeating earlier ones by their tokens, with runs from one
// pixel to far past deflate's longest match; inflated, the bytes are the rows'.
TEST(RunDeflate, InflatesToTheDescribedBytes) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    RunDeflater deflater;
    std::vector<uint8_t> expected;
    size_t previous_begin = 0, previous_end = 0;
    std::vector<uint8_t> previous_row;
    for (int row = 0; row < 1 + int(rng() % 12); ++row) {
      if (row > 0 && rng() % 3 == 0) {
        const size_t begin = deflater.tokens();
        deflater.append_copy(previous_begin, previous_end);
        previous_begin = begin;
        previous_end = deflater.tokens();
        expected.insert(expected.end(), previous_row.begin(), previous_row.end());
        continue;
      }
      std::vector<uint8_t> bytes = {uint8_t(rng() % 5)};
      previous_begin = deflater.tokens();
      deflater.literal(bytes[0]);
      for (int run = 0; run < 1 + int(rng() % 6); ++run) {
        const uint8_t colour[3] = {uint8_t(rng()), uint8_t(rng() % 3 * 127), uint8_t(rng())};
        const size_t pixels = 1 + (trial % 2 ? rng() % 4 : rng() % 400);
        for (uint8_t c : colour) deflater.literal(c);
        deflater.repeat_pixel(3 * (pixels - 1));
        for (size_t p = 0; p < pixels; ++p) bytes.insert(bytes.end(), colour, colour + 3);
      }
      previous_end = deflater.tokens();
      previous_row = bytes;
      expected.insert(expected.end(), bytes.begin(), bytes.end());
    }
    EXPECT_EQ(inflate_raw(deflater.finish(), expected.size()), expected) << "trial " << trial;
  }
}

// Nothing but literals (no match, so the one-bit distance code is never used), and nothing at
// all: still streams zlib accepts.
TEST(RunDeflate, LiteralsOnlyAndEmptyStreams) {
  RunDeflater literals;
  std::vector<uint8_t> expected;
  for (int i = 0; i < 300; ++i) {
    literals.literal(uint8_t(i * 7));
    expected.push_back(uint8_t(i * 7));
  }
  EXPECT_EQ(inflate_raw(literals.finish(), expected.size()), expected);
  EXPECT_TRUE(inflate_raw(RunDeflater{}.finish(), 0).empty());
}

// Frequencies that would make a Huffman tree deeper than 15 (Fibonacci weights) are limited,
// and the code stays complete (Kraft sum exactly 1).
TEST(RunDeflate, CodeLengthsRespectTheLimitAndStayComplete) {
  std::vector<uint64_t> frequency(30, 0);
  uint64_t a = 1, b = 1;
  for (uint64_t& f : frequency) {
    f = a;
    const uint64_t next = a + b;
    a = b;
    b = next;
  }
  for (const int limit : {15, 7}) {
    const std::vector<uint8_t> lengths = huffman_code_lengths(frequency, limit);
    double kraft = 0;
    for (uint8_t l : lengths) {
      EXPECT_GE(l, 1);
      EXPECT_LE(l, limit);
      kraft += std::ldexp(1.0, -int(l));
    }
    EXPECT_DOUBLE_EQ(kraft, 1.0) << "limit " << limit;
  }
}

// Adler-32 by runs equals zlib's over the bytes, for runs from none to far past the modulus
// (65521) and its double (the period of the triangle sums), after any prefix.
TEST(RunDeflate, Adler32ByRunsIsZlibsChecksum) {
  std::mt19937 rng(7);
  for (const size_t n : {size_t(0), size_t(1), size_t(2), size_t(255), size_t(5462), size_t(65521),
                         size_t(131042), size_t(131043), size_t(400000)}) {
    SCOPED_TRACE("run of " + std::to_string(n) + " pixels");
    std::vector<uint8_t> bytes(1 + rng() % 50);
    for (uint8_t& b : bytes) b = uint8_t(rng());
    Adler32 runs;
    runs.add(bytes.data(), bytes.size());
    const uint8_t pixel[3] = {uint8_t(rng()), 255, uint8_t(rng())};
    runs.add_repeated_pixel(pixel, n);
    for (size_t i = 0; i < n; ++i) bytes.insert(bytes.end(), pixel, pixel + 3);
    const uint8_t tail[2] = {9, 200};
    runs.add(tail, 2);
    bytes.insert(bytes.end(), tail, tail + 2);
    EXPECT_EQ(runs.value(),
              uint32_t(adler32(adler32(0L, Z_NULL, 0), bytes.data(), uInt(bytes.size()))));
  }
}

}  // namespace
}  // namespace unscatter
