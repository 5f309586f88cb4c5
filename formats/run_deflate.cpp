#include "formats/run_deflate.h"

#include <algorithm>
#include <array>
#include <queue>
#include <utility>

namespace unscatter {
namespace {

constexpr int kEndOfBlock = 256;
constexpr int kLiteralLengthSymbols = 286;
constexpr int kDistanceCodeThree = 2;  // distance code 2: distance 3, no extra bits

// Match lengths 3-258: symbols 257-285, base lengths and extra bits (RFC 1951 section 3.2.5).
constexpr std::array<unsigned, 29> kLengthBase = {3,  4,  5,  6,   7,   8,   9,   10,  11, 13,
                                                  15, 17, 19, 23,  27,  31,  35,  43,  51, 59,
                                                  67, 83, 99, 115, 131, 163, 195, 227, 258};
constexpr std::array<unsigned, 29> kLengthExtra = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2,
                                                   2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};

// Bits packed from the least significant; Huffman codes go most significant bit first.
class BitWriter {
 public:
  explicit BitWriter(std::vector<uint8_t>& out) : out_(out) {}
  void put(unsigned value, unsigned length) {
    bits_ |= uint64_t(value) << count_;
    count_ += length;
    while (count_ >= 8) {
      out_.push_back(uint8_t(bits_));
      bits_ >>= 8;
      count_ -= 8;
    }
  }
  void put_code(unsigned code, unsigned length) {
    unsigned reversed = 0;
    for (unsigned b = 0; b < length; ++b) reversed |= ((code >> b) & 1u) << (length - 1 - b);
    put(reversed, length);
  }
  void flush() {
    if (count_ > 0) out_.push_back(uint8_t(bits_));
    bits_ = 0;
    count_ = 0;
  }

 private:
  std::vector<uint8_t>& out_;
  uint64_t bits_ = 0;
  unsigned count_ = 0;
};

// Canonical codes for code lengths (RFC 1951 section 3.2.2).
std::vector<unsigned> canonical_codes(const std::vector<uint8_t>& lengths) {
  unsigned count[16] = {}, next[16] = {};
  for (uint8_t l : lengths) ++count[l];
  count[0] = 0;
  unsigned code = 0;
  for (int bits = 1; bits < 16; ++bits) {
    code = (code + count[bits - 1]) << 1;
    next[bits] = code;
  }
  std::vector<unsigned> codes(lengths.size(), 0);
  for (size_t s = 0; s < lengths.size(); ++s)
    if (lengths[s]) codes[s] = next[lengths[s]]++;
  return codes;
}

}  // namespace

std::vector<uint8_t> huffman_code_lengths(const std::vector<uint64_t>& frequency, int limit) {
  std::vector<uint64_t> weight = frequency;
  std::vector<uint8_t> lengths(frequency.size(), 0);
  for (;;) {
    // Nodes: leaves are symbols; ties broken by node index, so the result is deterministic.
    std::vector<int> parent;
    using Entry = std::pair<uint64_t, int>;
    std::priority_queue<Entry, std::vector<Entry>, std::greater<>> queue;
    std::vector<int> leaf_node(weight.size(), -1);
    for (size_t s = 0; s < weight.size(); ++s)
      if (weight[s] > 0) {
        leaf_node[s] = int(parent.size());
        queue.push({weight[s], int(parent.size())});
        parent.push_back(-1);
      }
    while (queue.size() > 1) {
      const Entry a = queue.top();
      queue.pop();
      const Entry b = queue.top();
      queue.pop();
      const int node = int(parent.size());
      parent.push_back(-1);
      parent[size_t(a.second)] = node;
      parent[size_t(b.second)] = node;
      queue.push({a.first + b.first, node});
    }
    int longest = 0;
    for (size_t s = 0; s < weight.size(); ++s) {
      if (leaf_node[s] < 0) continue;
      int depth = 0;
      for (int n = leaf_node[s]; parent[size_t(n)] >= 0; n = parent[size_t(n)]) ++depth;
      lengths[s] = uint8_t(std::max(depth, 1));
      longest = std::max(longest, depth);
    }
    if (longest <= limit) return lengths;
    // Flatten the distribution (rare symbols gain weight) until the tree is shallow enough.
    for (uint64_t& w : weight)
      if (w > 0) w = (w >> 1) | 1;
  }
}

void RunDeflater::literal(uint8_t value) {
  tokens_.push_back(value);
}

void RunDeflater::repeat_pixel(size_t length) {
  while (length > 0) {
    // Lengths are multiples of 3, so are the chunks (258 = 86 pixels): none is left below 3.
    const unsigned chunk = unsigned(std::min<size_t>(length, 258));
    unsigned i = 28;
    while (kLengthBase[i] > chunk) --i;
    tokens_.push_back((257 + i) | (chunk - kLengthBase[i]) << 9);
    length -= chunk;
  }
}

void RunDeflater::append_copy(size_t begin, size_t end) {
  // No reserve: an exact one per row would defeat the vector's geometric growth.
  for (size_t t = begin; t < end; ++t) tokens_.push_back(tokens_[t]);
}

std::vector<uint8_t> RunDeflater::finish() const {
  std::vector<uint64_t> frequency(kLiteralLengthSymbols, 0);
  for (uint32_t t : tokens_) ++frequency[t & 0x1FF];
  frequency[kEndOfBlock] = 1;
  // A complete code needs two symbols; a stream of nothing but the end gets a spare literal.
  if (std::count_if(frequency.begin(), frequency.end(), [](uint64_t f) { return f > 0; }) < 2)
    frequency[0] = 1;
  const std::vector<uint8_t> literal_lengths = huffman_code_lengths(frequency, 15);
  int literal_count = kLiteralLengthSymbols;
  while (literal_count > 257 && literal_lengths[size_t(literal_count - 1)] == 0) --literal_count;
  // Distance codes 0-2, only code 2 used: one code of one bit, as RFC 1951 allows.
  const std::vector<uint8_t> distance_lengths = {0, 0, 1};

  // The code lengths of both alphabets, run-length coded (symbols 16-18, RFC 1951 3.2.7).
  std::vector<uint8_t> all(literal_lengths.begin(), literal_lengths.begin() + literal_count);
  all.insert(all.end(), distance_lengths.begin(), distance_lengths.end());
  std::vector<std::pair<uint8_t, uint8_t>> runs;  // (symbol 0-18, extra bits value)
  for (size_t i = 0; i < all.size();) {
    size_t n = 1;
    while (i + n < all.size() && all[i + n] == all[i]) ++n;
    if (all[i] == 0 && n >= 3) {
      const size_t take = std::min<size_t>(n, 138);
      runs.push_back(take >= 11 ? std::pair{uint8_t(18), uint8_t(take - 11)}
                                : std::pair{uint8_t(17), uint8_t(take - 3)});
      i += take;
      continue;
    }
    runs.push_back({all[i], 0});
    size_t left = n - 1;
    i += 1;
    while (all[i - 1] != 0 && left >= 3) {
      const size_t take = std::min<size_t>(left, 6);
      runs.push_back({16, uint8_t(take - 3)});
      i += take;
      left -= take;
    }
  }
  std::vector<uint64_t> length_frequency(19, 0);
  for (const auto& r : runs) ++length_frequency[r.first];
  if (std::count_if(length_frequency.begin(), length_frequency.end(),
                    [](uint64_t f) { return f > 0; }) < 2)
    length_frequency[length_frequency[0] ? 1 : 0] = 1;
  const std::vector<uint8_t> length_lengths = huffman_code_lengths(length_frequency, 7);
  static constexpr int kOrder[19] = {16, 17, 18, 0, 8,  7, 9,  6, 10, 5,
                                     11, 4,  12, 3, 13, 2, 14, 1, 15};
  int order_count = 19;
  while (order_count > 4 && length_lengths[size_t(kOrder[order_count - 1])] == 0) --order_count;

  std::vector<uint8_t> out;
  BitWriter bits(out);
  bits.put(1, 1);  // BFINAL
  bits.put(2, 2);  // BTYPE 10: dynamic codes
  bits.put(unsigned(literal_count - 257), 5);
  bits.put(unsigned(distance_lengths.size() - 1), 5);
  bits.put(unsigned(order_count - 4), 4);
  for (int i = 0; i < order_count; ++i) bits.put(length_lengths[size_t(kOrder[i])], 3);
  const std::vector<unsigned> length_codes = canonical_codes(length_lengths);
  for (const auto& [symbol, extra] : runs) {
    bits.put_code(length_codes[symbol], length_lengths[symbol]);
    if (symbol == 16) bits.put(extra, 2);
    if (symbol == 17) bits.put(extra, 3);
    if (symbol == 18) bits.put(extra, 7);
  }
  const std::vector<unsigned> codes = canonical_codes(literal_lengths);
  const unsigned distance_code = canonical_codes(distance_lengths)[kDistanceCodeThree];
  for (uint32_t t : tokens_) {
    const unsigned symbol = t & 0x1FF;
    bits.put_code(codes[symbol], literal_lengths[symbol]);
    if (symbol > kEndOfBlock) {
      bits.put(t >> 9, kLengthExtra[symbol - 257]);
      bits.put_code(distance_code, 1);
    }
  }
  bits.put_code(codes[kEndOfBlock], literal_lengths[kEndOfBlock]);
  bits.flush();
  return out;
}

void Adler32::add(const uint8_t* bytes, size_t count) {
  constexpr uint64_t kModulus = 65521;
  for (size_t i = 0; i < count; ++i) {
    a_ += bytes[i];
    b_ += a_;
    // a and b stay far below 2^64 between reductions; reduce every byte for simplicity where
    // runs are short, as here (rows' first pixels).
    a_ %= kModulus;
    b_ %= kModulus;
  }
}

void Adler32::add_repeated_pixel(const uint8_t* pixel, size_t count) {
  // Appending m bytes d_1..d_m: A' = A + sum d_i, B' = B + m A + sum (m - i + 1) d_i. For the
  // pixel (d_0, d_1, d_2) n times, byte c of copy j has weight 3 (n - j) - c, so the weighted
  // sum is sum_c d_c (3 n (n + 1) / 2 - c n).
  constexpr uint64_t kModulus = 65521;
  const uint64_t n = count % (kModulus * 2), m = (3 * count) % kModulus;
  const uint64_t triangle = (3 * ((n * (n + 1) / 2) % kModulus)) % kModulus;
  uint64_t sum = 0, weighted = 0;
  for (uint64_t c = 0; c < 3; ++c) {
    sum += pixel[c];
    weighted +=
        pixel[c] * ((triangle + kModulus * 3 - (c * (count % kModulus)) % kModulus) % kModulus);
  }
  b_ = (b_ + m * a_ + weighted) % kModulus;
  a_ = (a_ + (sum * (count % kModulus))) % kModulus;
}

}  // namespace unscatter
