// Decoder of one fragment payload (layout in fragment_codec.h). Every field is checked before use;
// Draco sees a section only after its size, its Draco header and its point count were checked here.

#include "signcom/pack/fragment_codec.h"

#include <algorithm>
#include <bit>
#include <cassert>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <exception>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#elif defined(__aarch64__)
#include <arm_neon.h>
#endif

#include <draco/compression/decode.h>
#include <draco/compression/entropy/symbol_decoding.h>
#include <draco/core/decoder_buffer.h>
#include <draco/core/macros.h>
#include <draco/point_cloud/point_cloud.h>

namespace signcom::pack {
namespace {

using codec::kModeAllComponents;
using codec::kModeComponentMask;
using codec::kModeConstant;

std::string at(std::size_t offset) {
  return "fragment payload@byte " + std::to_string(offset);
}

// A bounds-checked little-endian reader over the payload.
class Reader {
 public:
  explicit Reader(std::span<const std::byte> bytes) : bytes_(bytes) {}

  std::size_t offset() const { return offset_; }
  std::size_t remaining() const { return bytes_.size() - offset_; }
  bool has(std::size_t n) const { return n <= remaining(); }

  // Callers check has() first.
  std::uint8_t u8() { return std::to_integer<std::uint8_t>(bytes_[offset_++]); }
  std::uint16_t u16() {
    const auto lo = u8();
    const auto hi = u8();
    return static_cast<std::uint16_t>(lo | (hi << 8));
  }
  std::uint32_t u32() {
    const std::uint32_t lo = u16();
    const std::uint32_t hi = u16();
    return lo | (hi << 16);
  }
  float f32() {
    const std::uint32_t v = u32();
    float f;
    std::memcpy(&f, &v, sizeof f);
    return f;
  }
  std::span<const std::byte> take(std::size_t n) {
    auto s = bytes_.subspan(offset_, n);
    offset_ += n;
    return s;
  }

 private:
  std::span<const std::byte> bytes_;
  std::size_t offset_ = 0;
};

std::unexpected<Error> truncated(const Reader& r, std::size_t need, const char* what) {
  return fail(ErrorCode::truncated, at(r.offset()),
              std::string("payload ends inside the ") + what + ": " + std::to_string(need) +
                  " bytes needed, " + std::to_string(r.remaining()) + " left");
}

int component_count(std::uint8_t mode) {
  return (mode & kModeComponentMask) == kModeAllComponents ? 4 : 3;
}

// Quantised samples of one position table (translations or markers).
struct PositionTable {
  float origin[3] = {0.0f, 0.0f, 0.0f};
  float step = 0.0f;
};

// Per-thread scratch reused by every decode on the thread: after the first decodes of the largest
// fragment shape, decoding allocates nothing of its own (Draco still allocates inside its decoder).
struct Scratch {
  std::vector<std::uint8_t> modes;
  std::vector<std::int32_t> scales;
  std::vector<std::int32_t> first;
  std::vector<std::int32_t> residuals[2];  // rotation sections (3 and 4 components)
  std::vector<std::int32_t> position_residuals;
  std::vector<std::int32_t> lanes;          // one rotation channel, component-major: [k * frames + t]
  std::vector<std::uint32_t> moving_index;  // position channels that move
  std::vector<std::int64_t> state;          // their running sums
};

Scratch& scratch() {
  thread_local Scratch s;
  return s;
}

// One section's residuals, read out of Draco into `residuals` (points x components).
struct Section {
  std::uint8_t order = 0;
  const std::int32_t* residuals = nullptr;
};

// The Draco header we write: "DRACO", bitstream 2.3, point cloud, sequential, no flags.
constexpr std::uint8_t kDracoHeader[11] = {'D', 'R', 'A', 'C', 'O', 2, 3, 0, 0, 0, 0};

// The bytes our encoder writes between the point count and the entropy-coded symbols of a
// section: one attributes decoder holding one attribute (GENERIC, DT_INT32, `components`
// components, not normalised, unique id 0), decoded by the sequential integer decoder, with no
// prediction (-2), compressed. Index kComponentsAt is the component count.
constexpr std::uint8_t kAttributeLayout[10] = {1, 1, 4, 5, 0, 0, 0, 1, 0xfe, 1};
constexpr std::size_t kComponentsAt = 4;
constexpr std::size_t kSymbolsAt = sizeof kDracoHeader + 4 + sizeof kAttributeLayout;

// Decoder of Draco's entropy-coded symbol stream (bitstream 2.3, as Draco's DecodeSymbols reads
// it), written for this codec's sections: no allocation after warm-up (tables live in per-thread
// storage), a coarse bucket table instead of a full precision-sized lookup table. The stream:
// u8 scheme (0 tagged, 1 raw).
//   raw: u8 max_bit_length B (1 .. 18), a rANS table, the rANS bytes; each symbol is one value.
//   tagged: a rANS table of precision 12, the rANS bytes, then an LSB-first bit stream; per
//     point one rANS symbol L (a bit length, <= 32), then `components` values of L bits each.
//     Bits past the end of the section read as 0.
// A rANS table: varint symbol count S (S / 64 <= bytes left), then S entries, each one byte b:
// b & 3 == 3: b >> 2 + 1 symbols of probability 0; else probability b >> 2 plus (b & 3) further
// bytes, byte i shifted left by 8 i - 2. The probabilities sum to 2^P, P = clamp(3 B / 2, 12, 20).
// The rANS bytes: varint size N (<= bytes left), N bytes read backwards; the state starts from the
// last 1 to 4 bytes (their top 2 bits say how many) plus 4 x 2^P, and must stay below 4 x 2^P x 256.
namespace symbols {

class ByteReader {
 public:
  ByteReader(const std::uint8_t* p, std::size_t n) : p_(p), n_(n) {}
  std::size_t left() const { return n_ - pos_; }
  const std::uint8_t* head() const { return p_ + pos_; }
  void skip(std::size_t n) { pos_ += n; }
  bool u8(std::uint8_t* v) {
    if (pos_ >= n_) return false;
    *v = p_[pos_++];
    return true;
  }
  // Draco's varint: 7 bits per byte, least significant group first, high bit = more follows;
  // at most `max_bytes` bytes; bits beyond the type's width are dropped.
  template <class T>
  bool varint(T* v, int max_bytes) {
    T value = 0;
    for (int i = 0; i < max_bytes; ++i) {
      std::uint8_t b;
      if (!u8(&b)) return false;
      if (7 * i < static_cast<int>(8 * sizeof(T))) value |= static_cast<T>(b & 0x7fu) << (7 * i);
      if ((b & 0x80u) == 0) {
        *v = value;
        return true;
      }
    }
    return false;
  }

 private:
  const std::uint8_t* p_;
  std::size_t n_;
  std::size_t pos_ = 0;
};

// One rANS decoder with its table. Symbols of probability 0 are left out of the table; `value`
// keeps each kept entry's symbol. A state's remainder finds its entry through a bucket table of
// about 8 buckets per kept entry (at most 2^P), then a short forward scan.
struct Rans {
  int precision_bits = 12;
  int bucket_shift = 0;  // remainder >> bucket_shift is its bucket
  std::uint32_t symbol_count = 0;
  std::vector<std::uint32_t> cum;    // kept entries' cumulative probability, plus a final 2^P
  std::vector<std::uint32_t> value;  // kept entries' symbols
  std::vector<std::uint32_t> start;  // per bucket: the first entry that may hold its remainders
  // Per remainder (when built): probability << 42 | (remainder - cumulative) << 21 | entry.
  std::vector<std::uint64_t> direct;
  const std::uint8_t* buf = nullptr;
  std::size_t offset = 0;
  std::uint32_t state = 0;

  bool read_table(ByteReader& r) {
    if (!r.varint(&symbol_count, 5)) return false;
    if (symbol_count / 64 > r.left()) return false;
    cum.clear();
    value.clear();
    const std::uint64_t total = std::uint64_t{1} << precision_bits;
    std::uint64_t sum = 0;
    for (std::uint32_t i = 0; i < symbol_count; ++i) {
      std::uint8_t b;
      if (!r.u8(&b)) return false;
      if ((b & 3u) == 3u) {
        const std::uint32_t zeros = b >> 2;
        if (std::uint64_t{i} + zeros >= symbol_count) return false;
        i += zeros;
        continue;
      }
      std::uint32_t prob = b >> 2;
      for (unsigned k = 0; k < (b & 3u); ++k) {
        std::uint8_t e;
        if (!r.u8(&e)) return false;
        prob |= static_cast<std::uint32_t>(e) << (8 * (k + 1) - 2);
      }
      if (prob == 0) continue;
      cum.push_back(static_cast<std::uint32_t>(sum));
      value.push_back(i);
      sum += prob;
      if (sum > total) return false;
    }
    if (symbol_count > 0 && sum != total) return false;
    cum.push_back(static_cast<std::uint32_t>(total));
    int bucket_bits = 4;
    while (bucket_bits < precision_bits && (std::size_t{1} << bucket_bits) < 8 * value.size()) ++bucket_bits;
    bucket_shift = precision_bits - bucket_bits;
    const int shift = bucket_shift;
    const std::size_t buckets = static_cast<std::size_t>(total >> shift);
    start.resize(buckets);
    std::uint32_t e = 0;
    for (std::size_t k = 0; k < buckets && !value.empty(); ++k) {
      const std::uint64_t lo = std::uint64_t{k} << shift;
      while (cum[e + 1] <= lo) ++e;
      start[k] = e;
    }
    return true;
  }

  bool start_decoding(ByteReader& r) {
    std::uint64_t size = 0;
    if (!r.varint(&size, 10)) return false;
    if (size > r.left() || size < 1 || size > static_cast<std::uint64_t>(std::numeric_limits<int>::max()))
      return false;
    buf = r.head();
    r.skip(static_cast<std::size_t>(size));
    const auto n = static_cast<std::size_t>(size);
    const unsigned tag = buf[n - 1] >> 6;
    const std::size_t used = tag + 1u;
    if (n < used) return false;
    offset = n - used;
    std::uint32_t x = 0;
    for (std::size_t k = 0; k < used; ++k) x |= static_cast<std::uint32_t>(buf[offset + k]) << (8 * k);
    x &= (std::uint32_t{1} << (8 * used - 2)) - 1u;
    const std::uint32_t base = std::uint32_t{4} << precision_bits;
    state = x + base;
    return state < base * 256u;
  }

  // Fills `direct` for every remainder: worth it when a section decodes at least 2^P / 8 symbols.
  void build_direct() {
    const std::size_t total = std::size_t{1} << precision_bits;
    direct.resize(total);
    for (std::size_t e = 0; e + 1 < cum.size(); ++e) {
      const std::uint64_t prob = cum[e + 1] - cum[e];
      for (std::uint32_t r = cum[e]; r < cum[e + 1]; ++r) {
        direct[r] = prob << 42 | std::uint64_t{r - cum[e]} << 21 | e;
      }
    }
  }

  // As run(), through `direct`.
  template <class Sink>
  void run_direct(std::size_t count, Sink&& sink) {
    const std::uint32_t base = std::uint32_t{4} << precision_bits;
    const std::uint32_t mask = (std::uint32_t{1} << precision_bits) - 1u;
    const int bits = precision_bits;
    const std::uint64_t* const d = direct.data();
    const std::uint32_t* const v = value.data();
    const std::uint8_t* const b = buf;
    std::size_t off = offset;
    std::uint32_t x = state;
    for (std::size_t i = 0; i < count; ++i) {
      while (x < base && off > 0) x = x * 256u + b[--off];
      const std::uint64_t entry = d[x & mask];
      x = (x >> bits) * static_cast<std::uint32_t>(entry >> 42) +
          static_cast<std::uint32_t>((entry >> 21) & 0x1fffffu);
      sink(i, v[entry & 0x1fffffu]);
    }
    offset = off;
    state = x;
  }

  // Decodes `count` symbols, calling sink(i, symbol) for each in order; the state lives in
  // locals meanwhile (the sink's stores cannot alias it). Callers have a table with at least one
  // kept entry.
  template <class Sink>
  void run(std::size_t count, Sink&& sink) {
    const std::uint32_t base = std::uint32_t{4} << precision_bits;
    const std::uint32_t mask = (std::uint32_t{1} << precision_bits) - 1u;
    const int bits = precision_bits;
    const int shift = bucket_shift;
    const std::uint32_t* const c = cum.data();
    const std::uint32_t* const v = value.data();
    const std::uint32_t* const st = start.data();
    const std::uint8_t* const b = buf;
    std::size_t off = offset;
    std::uint32_t x = state;
    for (std::size_t i = 0; i < count; ++i) {
      while (x < base && off > 0) x = x * 256u + b[--off];
      const std::uint32_t quo = x >> bits;
      const std::uint32_t rem = x & mask;
      std::uint32_t e = st[rem >> shift];
      while (c[e + 1] <= rem) ++e;
      const std::uint32_t lo = c[e];
      x = quo * (c[e + 1] - lo) + rem - lo;
      sink(i, v[e]);
    }
    offset = off;
    state = x;
  }
};

Rans& rans() {
  thread_local Rans r;
  return r;
}

// LSB-first bits; bits past the end read as 0 and the position stops at the end.
class BitReader {
 public:
  BitReader(const std::uint8_t* p, std::size_t n) : p_(p), n_(n), bits_(n * 8) {}
  // count <= 32.
  std::uint32_t get(std::uint32_t count) {
    if (count == 0) return 0;
    const std::size_t byte = pos_ >> 3;
    std::uint64_t word = 0;
    if (byte + 8 <= n_) {
      std::memcpy(&word, p_ + byte, 8);
      word = le64(word);
    } else {
      for (std::size_t k = 0; byte + k < n_; ++k) word |= std::uint64_t{p_[byte + k]} << (8 * k);
    }
    const std::uint32_t v =
        static_cast<std::uint32_t>((word >> (pos_ & 7u)) & ((std::uint64_t{1} << count) - 1u));
    pos_ = std::min(pos_ + count, bits_);
    return v;
  }
  // n values of `count` bits each into out[0 .. n - 1]; one 64-bit load when they fit in it.
  void get_n(std::uint32_t count, std::size_t n, std::uint32_t* out) {
    const std::size_t byte = pos_ >> 3;
    const std::uint32_t total = count * static_cast<std::uint32_t>(n);
    if (count == 0 || total + 7 > 64 || byte + 8 > n_ || pos_ + total > bits_) {
      for (std::size_t j = 0; j < n; ++j) out[j] = get(count);
      return;
    }
    std::uint64_t word;
    std::memcpy(&word, p_ + byte, 8);
    word = le64(word) >> (pos_ & 7u);
    const std::uint64_t mask = (std::uint64_t{1} << count) - 1u;
    for (std::size_t j = 0; j < n; ++j) {
      out[j] = static_cast<std::uint32_t>(word & mask);
      word >>= count;
    }
    pos_ += total;
  }
  // Moves past `count` bits (as get_n(count / n, n, ...) would), stopping at the end.
  void skip(std::size_t count) { pos_ = std::min(pos_ + count, bits_); }
  std::size_t bytes_used() const { return (pos_ + 7) / 8; }

 private:
  static std::uint64_t le64(std::uint64_t v) {
    if constexpr (std::endian::native == std::endian::little) {
      return v;
    } else {
      return __builtin_bswap64(v);
    }
  }
  const std::uint8_t* p_;
  std::size_t n_;
  std::size_t bits_;
  std::size_t pos_ = 0;
};

// Which points of a section are kept: the section is `channels` runs of `points` points each
// (channel-major), and the first `kept` points of every run are kept (kept <= points).
struct Keep {
  std::size_t points = 0;
  std::size_t kept = 0;
};

// Decodes `values` symbols (groups of `components`, one group per point) from all of [p, p + n)
// and writes those of the kept points to `out`, packed ([c * keep.kept + p] * components). Every
// symbol is decoded and every bit length read, kept or not, so the checks do not depend on `keep`.
// Returns false when the stream is malformed or does not end exactly at p + n.
bool decode(const std::uint8_t* p, std::size_t n, std::size_t values, int components, Keep keep,
            std::uint32_t* out) {
  ByteReader r(p, n);
  if (values == 0) return r.left() == 0;
  assert(keep.points > 0 && keep.kept <= keep.points &&
         values % (keep.points * static_cast<std::size_t>(components)) == 0);
  std::uint8_t scheme;
  if (!r.u8(&scheme)) return false;
  Rans& d = rans();
  if (scheme == 1) {
    std::uint8_t max_bits;
    if (!r.u8(&max_bits) || max_bits < 1 || max_bits > 18) return false;
    d.precision_bits = std::clamp(3 * max_bits / 2, 12, 20);
    if (!d.read_table(r) || d.value.empty() || !d.start_decoding(r)) return false;
    // Position of the next value inside its point and of that point inside its channel.
    int component = 0;
    std::size_t point = 0;
    std::uint32_t* o = out;
    auto sink = [&](std::size_t, std::uint32_t v) {
      if (point < keep.kept) *o++ = v;
      if (++component == components) {
        component = 0;
        if (++point == keep.points) point = 0;
      }
    };
    if ((std::size_t{1} << d.precision_bits) <= 8 * values) {
      d.build_direct();
      d.run_direct(values, sink);
    } else {
      d.run(values, sink);
    }
    return r.left() == 0;
  }
  if (scheme != 0) return false;
  d.precision_bits = 12;  // bit lengths: clamp(3 * 5 / 2, 12, 20)
  if (!d.read_table(r) || !d.start_decoding(r) || d.value.empty()) return false;
  BitReader bits(r.head(), r.left());
  const auto n_components = static_cast<std::size_t>(components);
  const std::size_t groups = (values + n_components - 1) / n_components;
  bool lengths_ok = true;
  std::size_t point = 0;  // the group's point inside its channel
  std::uint32_t* o = out;
  auto sink = [&](std::size_t, std::uint32_t length) {
    lengths_ok &= length <= 32;
    const std::uint32_t l = length <= 32 ? length : 0;
    if (point < keep.kept) {
      bits.get_n(l, n_components, o);
      o += n_components;
    } else {
      bits.skip(std::size_t{l} * n_components);
    }
    if (++point == keep.points) point = 0;
  };
  if ((std::size_t{1} << d.precision_bits) <= 8 * groups) {
    d.build_direct();
    d.run_direct(groups, sink);
  } else {
    d.run(groups, sink);
  }
  return lengths_ok && bits.bytes_used() == r.left();
}

}  // namespace symbols

using symbols::Keep;

// Fast path for the exact layout above: decodes the symbols straight into `dst` (points x
// components) and maps them to signed values as Draco's integer decoder does, without building
// a point cloud. Returns false when the bytes have another layout or the symbols do not decode
// to exactly the section; the caller then lets Draco's full decoder judge them.
bool decode_section_fast(std::span<const std::byte> bytes, int components, std::size_t points, Keep keep,
                         std::int32_t* dst) {
  if (bytes.size() <= kSymbolsAt) return false;
  for (std::size_t i = 0; i < sizeof kAttributeLayout; ++i) {
    const std::uint8_t want =
        i == kComponentsAt ? static_cast<std::uint8_t>(components) : kAttributeLayout[i];
    if (std::to_integer<std::uint8_t>(bytes[sizeof kDracoHeader + 4 + i]) != want) return false;
  }
  const std::size_t values = points * static_cast<std::size_t>(components);
  // Signed and unsigned variants of one integer type may alias.
  auto* sym = reinterpret_cast<std::uint32_t*>(dst);
  if (!symbols::decode(reinterpret_cast<const std::uint8_t*>(bytes.data()) + kSymbolsAt,
                       bytes.size() - kSymbolsAt, values, components, keep, sym)) {
    return false;
  }
  const std::size_t kept_values = points / keep.points * keep.kept * static_cast<std::size_t>(components);
  for (std::size_t i = 0; i < kept_values; ++i) {
    // Draco's symbol mapping: even symbols are s / 2, odd ones -(s / 2) - 1.
    const std::uint32_t v = sym[i];
    const std::uint32_t mag = v >> 1;
    dst[i] = (v & 1u) != 0 ? -static_cast<std::int32_t>(mag) - 1 : static_cast<std::int32_t>(mag);
  }
  return true;
}

// Reads one section of `channels` channels of `keep.points` points each; the residuals of each
// channel's first `keep.kept` points land in `storage`, packed channel-major ([c * keep.kept + p]
// * components; resized, capacity kept between calls).
Result<Section> read_section(Reader& r, int components, std::size_t channels, Keep keep, int index,
                             std::vector<std::int32_t>* storage) {
  const std::size_t expected_points = channels * keep.points;
  if (!r.has(5)) return truncated(r, 5, "section header");
  const std::size_t start = r.offset();
  Section section;
  section.order = r.u8();
  const std::uint32_t size = r.u32();
  if (expected_points == 0) {
    if (section.order != 0 || size != 0) {
      return fail(ErrorCode::mismatch, at(start) + " (section " + std::to_string(index) + ")",
                  "section holds " + std::to_string(size) + " bytes where its channels are all constant");
    }
    return section;
  }
  auto where = [&] { return at(start) + " (section " + std::to_string(index) + ")"; };
  if (section.order != 1 && section.order != 2) {
    return fail(ErrorCode::bad_value, where(),
                "prediction order " + std::to_string(section.order) + ", expected 1 or 2");
  }
  if (!r.has(size)) return truncated(r, size, "Draco section");
  const auto bytes = r.take(size);
  // Check what Draco would otherwise trust: its header and the point count that follows it.
  if (size < sizeof kDracoHeader + 4 || std::memcmp(bytes.data(), kDracoHeader, sizeof kDracoHeader) != 0) {
    return fail(ErrorCode::decode, where(), "section is not a sequential Draco point cloud of bitstream 2.3");
  }
  std::uint32_t points = 0;
  for (int i = 3; i >= 0; --i) {
    points = (points << 8) |
             std::to_integer<std::uint32_t>(bytes[sizeof kDracoHeader + static_cast<std::size_t>(i)]);
  }
  if (points != expected_points) {
    return fail(ErrorCode::decode, where(),
                "Draco section has " + std::to_string(points) + " points, header implies " +
                    std::to_string(expected_points));
  }
  const std::size_t n = static_cast<std::size_t>(components);
  const std::size_t kept_points = channels * keep.kept;
  // Point q of the packed output is point source_point(q) of the section.
  auto source_point = [&](std::size_t q) { return q / keep.kept * keep.points + q % keep.kept; };
  try {
    storage->resize(kept_points * n);
    if (decode_section_fast(bytes, components, expected_points, keep, storage->data())) {
      section.residuals = storage->data();
      return section;
    }
    draco::DecoderBuffer buffer;
    buffer.Init(reinterpret_cast<const char*>(bytes.data()), bytes.size());
    draco::Decoder decoder;
    auto decoded = decoder.DecodePointCloudFromBuffer(&buffer);
    if (!decoded.ok()) {
      return fail(ErrorCode::decode, where(),
                  "Draco refused the section: " + decoded.status().error_msg_string());
    }
    const std::unique_ptr<draco::PointCloud> cloud = std::move(decoded).value();
    if (cloud->num_points() != expected_points || cloud->num_attributes() != 1) {
      return fail(ErrorCode::decode, where(), "Draco section has an unexpected point or attribute count");
    }
    const draco::PointAttribute* att = cloud->attribute(0);
    if (att->attribute_type() != draco::GeometryAttribute::GENERIC || att->data_type() != draco::DT_INT32 ||
        att->num_components() != components) {
      return fail(ErrorCode::decode, where(),
                  "Draco attribute is not GENERIC int32 with " + std::to_string(components) + " components");
    }
    std::int32_t* dst = storage->data();
    const draco::DataBuffer* data = att->buffer();
    const std::size_t row = n * sizeof(std::int32_t);
    const std::int64_t stride = att->byte_stride();
    const std::int64_t offset = att->byte_offset();
    if (data == nullptr || stride < static_cast<std::int64_t>(row) || offset < 0) {
      return fail(ErrorCode::decode, where(), "Draco attribute buffer has an unexpected layout");
    }
    const std::size_t ustride = static_cast<std::size_t>(stride);
    const std::size_t uoffset = static_cast<std::size_t>(offset);
    // Every value index used below is < att->size(); its row must lie inside the buffer.
    if (att->size() == 0 || uoffset + (att->size() - 1) * ustride + row > data->data_size()) {
      return fail(ErrorCode::decode, where(), "Draco attribute buffer is smaller than its values");
    }
    const std::uint8_t* base = data->data() + uoffset;
    if (att->is_mapping_identity()) {
      if (att->size() < expected_points) {
        return fail(ErrorCode::decode, where(), "Draco attribute has fewer values than points");
      }
      if (ustride == row && keep.kept == keep.points) {
        std::memcpy(dst, base, expected_points * row);
      } else {
        for (std::size_t q = 0; q < kept_points; ++q)
          std::memcpy(dst + q * n, base + source_point(q) * ustride, row);
      }
    } else {
      for (std::size_t q = 0; q < kept_points; ++q) {
        const draco::AttributeValueIndex v =
            att->mapped_index(draco::PointIndex(static_cast<std::uint32_t>(source_point(q))));
        if (v.value() >= att->size())
          return fail(ErrorCode::decode, where(), "Draco attribute value out of range");
        std::memcpy(dst + q * n, base + std::size_t{v.value()} * ustride, row);
      }
    }
  } catch (const std::exception& e) {
    return fail(ErrorCode::decode, where(), std::string("Draco failed: ") + e.what());
  }
  section.residuals = storage->data();
  return section;
}

// Decodes one position table and its section: frames [range.first, range.first + range.count)
// into out's rows 0 .. range.count - 1. With `common_mode` (markers from codec version 3) the
// section's first channel is added to every channel's residuals.
Result<void> decode_positions(Reader& r, std::uint32_t frames, FrameRange range, std::uint16_t channels,
                              int bits, int section_index, bool common_mode, std::span<glm::vec3> out,
                              const char* what) {
  const std::size_t table = 16 + std::size_t{channels} * 7;
  if (!r.has(table)) return truncated(r, table, what);
  const std::size_t start = r.offset();
  PositionTable pt;
  for (float& o : pt.origin) o = r.f32();
  pt.step = r.f32();
  if (!std::isfinite(pt.origin[0]) || !std::isfinite(pt.origin[1]) || !std::isfinite(pt.origin[2]) ||
      !std::isfinite(pt.step) || pt.step < 0.0f) {
    return fail(ErrorCode::bad_value, at(start), std::string(what) + " origin or step is not finite");
  }
  Scratch& s = scratch();
  s.modes.resize(channels);
  std::size_t moving = 0;
  for (auto& m : s.modes) {
    m = r.u8();
    if (m != 0 && m != kModeConstant) {
      return fail(ErrorCode::bad_value, at(r.offset() - 1),
                  std::string(what) + " channel mode " + std::to_string(m));
    }
    if (m == 0) ++moving;
  }
  s.first.resize(std::size_t{channels} * 3);
  const std::int32_t hi = static_cast<std::int32_t>((std::int64_t{1} << bits) - 1);
  for (auto& v : s.first) {
    v = r.u16();
    if (v > hi)
      return fail(ErrorCode::bad_value, at(r.offset() - 2), std::string(what) + " value exceeds its bits");
  }
  const std::uint32_t end = range.first + range.count;
  const std::size_t lead = common_mode && moving > 0 ? 1 : 0;
  // Frame t > 0 is point t - 1 of its channel: frames up to end - 1 need end - 1 points.
  const Keep keep{frames - std::size_t{1}, end - std::size_t{1}};
  auto section =
      read_section(r, 3, frames > 1 ? moving + lead : 0, keep, section_index, &s.position_residuals);
  if (!section) return std::unexpected(section.error());
  // One channel's residuals in the section's storage.
  const std::size_t row = keep.kept * 3;
  if (lead != 0) {
    // The section's storage is this thread's scratch: the common channel is added in place.
    std::int32_t* res = s.position_residuals.data();
    for (std::size_t c = 1; c <= moving; ++c) {
      std::int32_t* dst = res + c * row;
      bool ok = true;
      for (std::size_t i = 0; i < row; ++i) {
        const std::int64_t v = std::int64_t{dst[i]} + res[i];
        ok &= v >= std::numeric_limits<std::int32_t>::min() && v <= std::numeric_limits<std::int32_t>::max();
        dst[i] = static_cast<std::int32_t>(v);
      }
      if (!ok) return fail(ErrorCode::decode, at(start), std::string(what) + " residuals overflow");
    }
  }
  const glm::vec3 origin(pt.origin[0], pt.origin[1], pt.origin[2]);
  const float step = pt.step;
  glm::vec3* dst = out.data();  // frame t's row is t - range.first
  auto place = [&](const std::int64_t* v) {
    return glm::vec3(origin.x + static_cast<float>(v[0]) * step, origin.y + static_cast<float>(v[1]) * step,
                     origin.z + static_cast<float>(v[2]) * step);
  };
  // Frame-major over the moving channels: each frame's output is written in one pass, and the
  // channels' independent sums overlap. Values are clamped to [0, hi] as they go (bounded int64
  // arithmetic); any clamp refuses the payload.
  s.moving_index.clear();
  s.state.assign(moving * 6, 0);  // per moving channel: prev x, y, z, delta x, y, z
  for (std::size_t c = 0; c < channels; ++c) {
    const std::int32_t* f0 = s.first.data() + c * 3;
    if (s.modes[c] == kModeConstant) {
      const std::int64_t v[3] = {f0[0], f0[1], f0[2]};
      const glm::vec3 p = place(v);
      for (std::uint32_t t = 0; t < range.count; ++t) dst[std::size_t{t} * channels + c] = p;
      continue;
    }
    std::int64_t* st = s.state.data() + s.moving_index.size() * 6;
    for (int k = 0; k < 3; ++k) st[k] = f0[k];
    if (range.first == 0) dst[c] = place(st);
    s.moving_index.push_back(static_cast<std::uint32_t>(c));
  }
  const std::int32_t* res = keep.kept > 0 ? section->residuals + lead * row : nullptr;
  const bool order2 = section->order == 2;
  bool clamped = false;
  // Frames [from, to): integrated, and placed when `Place`.
  auto integrate = [&]<bool Place>(std::uint32_t from, std::uint32_t to) {
    for (std::uint32_t t = from; t < to; ++t) {
      glm::vec3* frame_out = Place ? dst + std::size_t{t - range.first} * channels : nullptr;
      for (std::size_t m = 0; m < s.moving_index.size(); ++m) {
        std::int64_t* st = s.state.data() + m * 6;
        const std::int32_t* rs = res + m * row + std::size_t{t - 1} * 3;
        for (int k = 0; k < 3; ++k) {
          // Order 2 predicts prev + (prev - prev2) from frame 2 on; frame 1 predicts prev.
          const std::int64_t raw = st[k] + (order2 ? st[3 + k] : 0) + rs[k];
          const std::int64_t next = std::min<std::int64_t>(hi, std::max<std::int64_t>(0, raw));
          clamped |= next != raw;
          st[3 + k] = next - st[k];
          st[k] = next;
        }
        if constexpr (Place) frame_out[s.moving_index[m]] = place(st);
      }
    }
  };
  const std::uint32_t placed_from = std::max<std::uint32_t>(1, range.first);
  integrate.template operator()<false>(1, placed_from);
  integrate.template operator()<true>(placed_from, end);
  if (clamped) {
    return fail(ErrorCode::decode, at(start), std::string(what) + " residuals leave the quantisation range");
  }
  return {};
}

// Writes one decoded rotation: the N stored components (quantised, scale `inv`), the dropped one
// rebuilt when N == 3, normalised. rebuild_rotations computes the same values four frames at a
// time with the same operations in the same order, so both give identical floats.
template <int N>
inline glm::quat make_quat(const std::int32_t* v, float inv, int dropped) {
  float c[4];
  if constexpr (N == 4) {
    for (int k = 0; k < 4; ++k) c[k] = static_cast<float>(v[k]) * inv;
  } else {
    float sum = 0.0f;
    for (int k = 0, i = 0; k < 4; ++k) {
      if (k == dropped) continue;
      c[k] = static_cast<float>(v[i++]) * inv;
      sum += c[k] * c[k];
    }
    c[dropped] = std::sqrt(std::max(0.0f, 1.0f - sum));
  }
  const float len2 = c[0] * c[0] + c[1] * c[1] + c[2] * c[2] + c[3] * c[3];
  if (!(len2 > 0.0f)) return glm::quat(1.0f, 0.0f, 0.0f, 0.0f);
  const float il = 1.0f / std::sqrt(len2);
  return glm::quat(c[3] * il, c[0] * il, c[1] * il, c[2] * il);
}

// Four lanes of float: SSE2 on x86-64, NEON on arm64, plain arrays elsewhere. Every operation is
// the correctly rounded IEEE one, lane by lane, as in make_quat.
#if defined(__SSE2__)
using F4 = __m128;
inline F4 f4_from_i32(const std::int32_t* p) {
  return _mm_cvtepi32_ps(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)));
}
inline F4 f4_set(float v) {
  return _mm_set1_ps(v);
}
inline F4 f4_add(F4 a, F4 b) {
  return _mm_add_ps(a, b);
}
inline F4 f4_sub(F4 a, F4 b) {
  return _mm_sub_ps(a, b);
}
inline F4 f4_mul(F4 a, F4 b) {
  return _mm_mul_ps(a, b);
}
inline F4 f4_div(F4 a, F4 b) {
  return _mm_div_ps(a, b);
}
inline F4 f4_sqrt(F4 a) {
  return _mm_sqrt_ps(a);
}
// std::max(0, a): a where 0 < a, else 0 (NaN included).
inline F4 f4_max0(F4 a) {
  return _mm_and_ps(_mm_cmplt_ps(_mm_setzero_ps(), a), a);
}
// where len2 > 0: v, else `otherwise`.
inline F4 f4_select_positive(F4 len2, F4 v, F4 otherwise) {
  const F4 m = _mm_cmplt_ps(_mm_setzero_ps(), len2);
  return _mm_or_ps(_mm_and_ps(m, v), _mm_andnot_ps(m, otherwise));
}
inline void f4_store(float* p, F4 a) {
  _mm_storeu_ps(p, a);
}
// Stores lane l of (x, y, z, w) as the four floats at out + l * stride.
inline void f4_store_transposed(float* out, std::size_t stride, F4 x, F4 y, F4 z, F4 w) {
  _MM_TRANSPOSE4_PS(x, y, z, w);
  _mm_storeu_ps(out, x);
  _mm_storeu_ps(out + stride, y);
  _mm_storeu_ps(out + 2 * stride, z);
  _mm_storeu_ps(out + 3 * stride, w);
}
#elif defined(__aarch64__)
using F4 = float32x4_t;
inline F4 f4_from_i32(const std::int32_t* p) {
  return vcvtq_f32_s32(vld1q_s32(p));
}
inline F4 f4_set(float v) {
  return vdupq_n_f32(v);
}
inline F4 f4_add(F4 a, F4 b) {
  return vaddq_f32(a, b);
}
inline F4 f4_sub(F4 a, F4 b) {
  return vsubq_f32(a, b);
}
inline F4 f4_mul(F4 a, F4 b) {
  return vmulq_f32(a, b);
}
inline F4 f4_div(F4 a, F4 b) {
  return vdivq_f32(a, b);
}
inline F4 f4_sqrt(F4 a) {
  return vsqrtq_f32(a);
}
inline F4 f4_max0(F4 a) {
  return vreinterpretq_f32_u32(vandq_u32(vcltq_f32(vdupq_n_f32(0.0f), a), vreinterpretq_u32_f32(a)));
}
inline F4 f4_select_positive(F4 len2, F4 v, F4 otherwise) {
  return vbslq_f32(vcltq_f32(vdupq_n_f32(0.0f), len2), v, otherwise);
}
inline void f4_store(float* p, F4 a) {
  vst1q_f32(p, a);
}
inline void f4_store_transposed(float* out, std::size_t stride, F4 x, F4 y, F4 z, F4 w) {
  const float32x4x2_t xy = vzipq_f32(x, y);  // x0 y0 x1 y1, x2 y2 x3 y3
  const float32x4x2_t zw = vzipq_f32(z, w);
  vst1q_f32(out, vcombine_f32(vget_low_f32(xy.val[0]), vget_low_f32(zw.val[0])));
  vst1q_f32(out + stride, vcombine_f32(vget_high_f32(xy.val[0]), vget_high_f32(zw.val[0])));
  vst1q_f32(out + 2 * stride, vcombine_f32(vget_low_f32(xy.val[1]), vget_low_f32(zw.val[1])));
  vst1q_f32(out + 3 * stride, vcombine_f32(vget_high_f32(xy.val[1]), vget_high_f32(zw.val[1])));
}
#else
struct F4 {
  float v[4];
};
inline F4 f4_from_i32(const std::int32_t* p) {
  return {{static_cast<float>(p[0]), static_cast<float>(p[1]), static_cast<float>(p[2]),
           static_cast<float>(p[3])}};
}
inline F4 f4_set(float x) {
  return {{x, x, x, x}};
}
template <class Op>
inline F4 f4_map(F4 a, F4 b, Op op) {
  for (int i = 0; i < 4; ++i) a.v[i] = op(a.v[i], b.v[i]);
  return a;
}
inline F4 f4_add(F4 a, F4 b) {
  return f4_map(a, b, [](float x, float y) { return x + y; });
}
inline F4 f4_sub(F4 a, F4 b) {
  return f4_map(a, b, [](float x, float y) { return x - y; });
}
inline F4 f4_mul(F4 a, F4 b) {
  return f4_map(a, b, [](float x, float y) { return x * y; });
}
inline F4 f4_div(F4 a, F4 b) {
  return f4_map(a, b, [](float x, float y) { return x / y; });
}
inline F4 f4_sqrt(F4 a) {
  for (float& x : a.v) x = std::sqrt(x);
  return a;
}
inline F4 f4_max0(F4 a) {
  for (float& x : a.v) x = std::max(0.0f, x);
  return a;
}
inline F4 f4_select_positive(F4 len2, F4 v, F4 otherwise) {
  for (int i = 0; i < 4; ++i) v.v[i] = len2.v[i] > 0.0f ? v.v[i] : otherwise.v[i];
  return v;
}
inline void f4_store(float* p, F4 a) {
  std::memcpy(p, a.v, sizeof a.v);
}
inline void f4_store_transposed(float* out, std::size_t stride, F4 x, F4 y, F4 z, F4 w) {
  for (std::size_t l = 0; l < 4; ++l) {
    float* q = out + l * stride;
    q[0] = x.v[l];
    q[1] = y.v[l];
    q[2] = z.v[l];
    q[3] = w.v[l];
  }
}
#endif

static_assert(sizeof(glm::quat) == 4 * sizeof(float) && offsetof(glm::quat, x) == 0 &&
                  offsetof(glm::quat, w) == 12,
              "rebuild_rotations writes quaternions as x, y, z, w");

// Integrates frames 0 .. frames - 1 of one rotation channel's N components into `lanes`
// (component-major, `padded` >= frames per component, frames past the last holding copies of the
// last). Values are clamped to
// [-scale, scale] as they go, which keeps the int64 arithmetic bounded; returns false when any
// value had to be clamped (the payload is refused).
template <int N, int Order>
bool integrate_lanes(const std::int32_t* first, const std::int32_t* residuals, std::uint32_t frames,
                     std::uint32_t padded, std::int32_t scale, std::int32_t* lanes) {
  std::int64_t prev[N];
  std::int64_t delta[N];  // prev - prev2 (order 2)
  for (int k = 0; k < N; ++k) {
    prev[k] = first[k];
    delta[k] = 0;
    lanes[static_cast<std::size_t>(k) * padded] = first[k];
  }
  const std::int64_t lo = -scale;
  const std::int64_t hi = scale;
  bool clamped = false;
  for (std::uint32_t t = 1; t < frames; ++t) {
    const std::int32_t* r = residuals + std::size_t{t - 1} * N;
    for (int k = 0; k < N; ++k) {
      // Order 2 predicts prev + (prev - prev2) from frame 2 on; frame 1 predicts prev.
      const std::int64_t raw = prev[k] + (Order == 2 ? delta[k] : 0) + r[k];
      const std::int64_t next = std::min(hi, std::max(lo, raw));
      clamped |= next != raw;
      if (Order == 2) delta[k] = next - prev[k];
      prev[k] = next;
      lanes[static_cast<std::size_t>(k) * padded + t] = static_cast<std::int32_t>(next);
    }
  }
  for (int k = 0; k < N; ++k) {
    for (std::uint32_t t = frames; t < padded; ++t) {
      lanes[static_cast<std::size_t>(k) * padded + t] =
          lanes[static_cast<std::size_t>(k) * padded + frames - 1];
    }
  }
  return !clamped;
}

// Writes frames [first, frames) of joint j from `lanes` (as integrate_lanes leaves them, padded
// >= first + the count rounded up to 4) to dst's rows 0 .. frames - first - 1: the arithmetic of
// make_quat<N>, four frames at a time, lane by lane (so a frame's value does not depend on
// `first`). `Dropped` is the rebuilt component (N == 3).
template <int N, int Dropped>
void rebuild_rotations(const std::int32_t* lanes, std::uint32_t first, std::uint32_t frames,
                       std::uint32_t padded, float inv, glm::quat* dst, std::size_t joints) {
  const F4 vinv = f4_set(inv);
  const F4 one = f4_set(1.0f);
  for (std::uint32_t t = first; t < frames; t += 4) {
    F4 c[4];
    if constexpr (N == 4) {
      for (int k = 0; k < 4; ++k)
        c[k] = f4_mul(f4_from_i32(lanes + static_cast<std::size_t>(k) * padded + t), vinv);
    } else {
      F4 sum = f4_set(0.0f);
      for (int k = 0, i = 0; k < 4; ++k) {
        if (k == Dropped) continue;
        c[k] = f4_mul(f4_from_i32(lanes + static_cast<std::size_t>(i++) * padded + t), vinv);
        sum = f4_add(sum, f4_mul(c[k], c[k]));
      }
      c[Dropped] = f4_sqrt(f4_max0(f4_sub(one, sum)));
    }
    const F4 len2 = f4_add(f4_add(f4_add(f4_mul(c[0], c[0]), f4_mul(c[1], c[1])), f4_mul(c[2], c[2])),
                           f4_mul(c[3], c[3]));
    const F4 il = f4_div(one, f4_sqrt(len2));
    F4 q[4];
    for (int k = 0; k < 4; ++k)
      q[k] = f4_select_positive(len2, f4_mul(c[k], il), f4_set(k == 3 ? 1.0f : 0.0f));
    const std::size_t row = t - first;
    if (frames - t >= 4) {
      f4_store_transposed(&dst[row * joints].x, joints * 4, q[0], q[1], q[2], q[3]);
      continue;
    }
    alignas(16) float out[4][4];  // [component x, y, z, w][lane]
    for (int k = 0; k < 4; ++k) f4_store(out[k], q[k]);
    const std::uint32_t lanes_used = frames - t;
    for (std::uint32_t l = 0; l < lanes_used; ++l) {
      float* quat = &dst[(row + l) * joints].x;
      quat[0] = out[0][l];
      quat[1] = out[1][l];
      quat[2] = out[2][l];
      quat[3] = out[3][l];
    }
  }
}

// Lanes per component that one channel's frames [range.first, range.first + range.count) need.
std::uint32_t lane_frames(FrameRange range) {
  return range.first + ((range.count + 3u) & ~3u);
}

// One moving joint: integrate frames up to the range's last, then rebuild the range with the
// joint's dropped component fixed at compile time.
template <int N>
bool decode_rotation_channel(int order, int dropped, const std::int32_t* first, const std::int32_t* residuals,
                             FrameRange range, std::int32_t scale, std::int32_t* lanes, glm::quat* dst,
                             std::size_t joints) {
  const std::uint32_t end = range.first + range.count;
  const std::uint32_t padded = lane_frames(range);
  const bool ok = order == 2 ? integrate_lanes<N, 2>(first, residuals, end, padded, scale, lanes)
                             : integrate_lanes<N, 1>(first, residuals, end, padded, scale, lanes);
  if (!ok) return false;
  const float inv = 1.0f / static_cast<float>(scale);
  const std::uint32_t from = range.first;
  if constexpr (N == 4) {
    rebuild_rotations<4, 0>(lanes, from, end, padded, inv, dst, joints);
  } else {
    switch (dropped) {
      case 0:
        rebuild_rotations<3, 0>(lanes, from, end, padded, inv, dst, joints);
        break;
      case 1:
        rebuild_rotations<3, 1>(lanes, from, end, padded, inv, dst, joints);
        break;
      case 2:
        rebuild_rotations<3, 2>(lanes, from, end, padded, inv, dst, joints);
        break;
      default:
        rebuild_rotations<3, 3>(lanes, from, end, padded, inv, dst, joints);
        break;
    }
  }
  return true;
}

// Decodes the rotation tables and sections: frames [range.first, range.first + range.count) into
// out's rows 0 .. range.count - 1.
Result<void> decode_rotations(Reader& r, std::uint32_t frames, FrameRange range, std::uint16_t joints,
                              int bits, std::span<glm::quat> out) {
  if (!r.has(joints)) return truncated(r, joints, "rotation modes");
  Scratch& s = scratch();
  s.modes.resize(joints);
  std::size_t first_count = 0;
  std::size_t moving[2] = {0, 0};  // [dropped component, all components]
  for (auto& m : s.modes) {
    m = r.u8();
    if ((m & ~(kModeComponentMask | kModeConstant)) != 0 || (m & kModeComponentMask) > kModeAllComponents) {
      return fail(ErrorCode::bad_value, at(r.offset() - 1), "rotation mode " + std::to_string(m));
    }
    const int n = component_count(m);
    first_count += static_cast<std::size_t>(n);
    if ((m & kModeConstant) == 0) ++moving[n == 4 ? 1 : 0];
  }
  if (!r.has(std::size_t{joints} * 2 + first_count * 2)) {
    return truncated(r, std::size_t{joints} * 2 + first_count * 2, "rotation scales and first frames");
  }
  const std::int32_t max_scale = codec::rotation_scale(bits);
  s.scales.resize(joints);
  for (auto& v : s.scales) {
    v = r.u16();
    if (v < 1 || v > max_scale) {
      return fail(ErrorCode::bad_value, at(r.offset() - 2),
                  "rotation scale " + std::to_string(v) + ", expected 1 .. " + std::to_string(max_scale));
    }
  }
  s.first.resize(first_count);
  {
    std::size_t i = 0;
    for (std::size_t j = 0; j < joints; ++j) {
      for (int k = 0; k < component_count(s.modes[j]); ++k, ++i) {
        s.first[i] = static_cast<std::int16_t>(r.u16());
        if (s.first[i] > s.scales[j] || s.first[i] < -s.scales[j]) {
          return fail(ErrorCode::bad_value, at(r.offset() - 2), "rotation value exceeds its scale");
        }
      }
    }
  }
  const std::size_t start = r.offset();
  // Frame t > 0 is point t - 1 of its channel: frames up to the range's last need that many points.
  const Keep keep{frames - std::size_t{1}, range.first + std::size_t{range.count} - 1};
  Section sections[2];
  for (int k = 0; k < 2; ++k) {
    auto section = read_section(r, k == 0 ? 3 : 4, frames > 1 ? moving[k] : 0, keep, k, &s.residuals[k]);
    if (!section) return std::unexpected(section.error());
    sections[k] = *section;
  }
  glm::quat* dst = out.data();
  s.lanes.resize(std::size_t{4} * lane_frames(range));
  std::size_t slot[2] = {0, 0};
  std::size_t first_at = 0;
  for (std::size_t j = 0; j < joints; ++j) {
    const std::int32_t scale = s.scales[j];
    const float inv = 1.0f / static_cast<float>(scale);
    const std::uint8_t mode = s.modes[j];
    const int n = component_count(mode);
    const int k = n == 4 ? 1 : 0;
    const int dropped = mode & kModeComponentMask;
    const std::int32_t* f0 = s.first.data() + first_at;
    first_at += static_cast<std::size_t>(n);
    if ((mode & kModeConstant) != 0) {
      const glm::quat q = n == 4 ? make_quat<4>(f0, inv, dropped) : make_quat<3>(f0, inv, dropped);
      for (std::uint32_t t = 0; t < range.count; ++t) dst[std::size_t{t} * joints + j] = q;
      continue;
    }
    const std::int32_t* res = sections[k].residuals + slot[k] * keep.kept * static_cast<std::size_t>(n);
    ++slot[k];
    const bool ok = n == 4 ? decode_rotation_channel<4>(sections[k].order, dropped, f0, res, range, scale,
                                                        s.lanes.data(), dst + j, joints)
                           : decode_rotation_channel<3>(sections[k].order, dropped, f0, res, range, scale,
                                                        s.lanes.data(), dst + j, joints);
    if (!ok) return fail(ErrorCode::decode, at(start), "rotation residuals leave the quantisation range");
  }
  return {};
}

}  // namespace

Result<void> decode_fragment(std::span<const std::byte> payload, const FragmentView& out) {
  return decode_fragment_frames(payload, out, FrameRange{0, out.frame_count});
}

Result<void> decode_fragment_frames(std::span<const std::byte> payload, const FragmentView& out,
                                    FrameRange range) {
  Reader r(payload);
  if (!r.has(codec::kFixedHeaderSize)) return truncated(r, codec::kFixedHeaderSize, "codec header");
  for (std::uint8_t m : codec::kMagic) {
    if (r.u8() != m) {
      return fail(ErrorCode::bad_magic, at(0), "fragment payload does not start with \"SCFC\"");
    }
  }
  const std::uint8_t version = r.u8();
  if (version < codec::kMinVersion || version > codec::kVersion) {
    return fail(ErrorCode::bad_version, at(4),
                "codec version " + std::to_string(version) + ", expected " +
                    std::to_string(codec::kMinVersion) + " to " + std::to_string(codec::kVersion));
  }
  const int rotation_bits = r.u8();
  const int position_bits = r.u8();
  r.u8();
  const std::uint32_t frames = r.u32();
  const std::uint16_t joints = r.u16();
  const std::uint16_t translated = r.u16();
  const std::uint16_t markers = r.u16();
  r.u16();
  if (frames != out.frame_count || joints != out.joint_count || translated != out.translated_count ||
      markers != out.marker_count) {
    return fail(ErrorCode::mismatch, at(8),
                "payload holds " + std::to_string(frames) + " frames, " + std::to_string(joints) +
                    " joints, " + std::to_string(translated) + " translations, " + std::to_string(markers) +
                    " markers; expected " + std::to_string(out.frame_count) + ", " +
                    std::to_string(out.joint_count) + ", " + std::to_string(out.translated_count) + ", " +
                    std::to_string(out.marker_count));
  }
  if (frames == 0) return fail(ErrorCode::bad_value, at(8), "fragment has no frames");
  if (range.count == 0 || range.first >= frames || range.count > frames - range.first) {
    return fail(ErrorCode::mismatch, at(8),
                "frames [" + std::to_string(range.first) + ", +" + std::to_string(range.count) +
                    ") are not a non-empty range of the fragment's " + std::to_string(frames));
  }
  const std::size_t f = range.count;
  if (out.rotations.size() < f * joints || out.translations.size() < f * translated ||
      out.markers.size() < f * markers || out.marker_valid.size() < f * markers) {
    return fail(ErrorCode::mismatch, at(8), "output spans are smaller than the frames decoded");
  }
  if (joints > 0 && (rotation_bits < codec::kMinBits || rotation_bits > codec::kMaxBits)) {
    return fail(ErrorCode::bad_value, at(5), "rotation bits " + std::to_string(rotation_bits));
  }
  if ((translated > 0 || markers > 0) &&
      (position_bits < codec::kMinBits || position_bits > codec::kMaxBits)) {
    return fail(ErrorCode::bad_value, at(6), "position bits " + std::to_string(position_bits));
  }
  if (joints > 0) {
    if (auto ok = decode_rotations(r, frames, range, joints, rotation_bits, out.rotations); !ok) return ok;
  } else {
    for (int s = 0; s < 2; ++s) {
      if (auto sec = read_section(r, 3, 0, {}, s, nullptr); !sec) return std::unexpected(sec.error());
    }
  }
  if (translated > 0) {
    if (auto ok = decode_positions(r, frames, range, translated, position_bits, 2, false, out.translations,
                                   "translation table");
        !ok)
      return ok;
  } else if (auto sec = read_section(r, 3, 0, {}, 2, nullptr); !sec) {
    return std::unexpected(sec.error());
  }
  if (markers > 0) {
    const std::size_t mask_bytes = (std::size_t{frames} * markers + 7) / 8;
    // The validity mask precedes the marker table so that the table's section comes last.
    if (!r.has(mask_bytes)) return truncated(r, mask_bytes, "marker validity mask");
    const auto mask = r.take(mask_bytes);
    // Samples [lo, hi) of the mask are the range's.
    const std::size_t lo = std::size_t{range.first} * markers;
    const std::size_t hi = lo + f * markers;
    std::uint8_t* valid = out.marker_valid.data();
    auto bit = [&](std::size_t i) {
      return static_cast<std::uint8_t>((std::to_integer<unsigned>(mask[i / 8]) >> (i % 8)) & 1u);
    };
    std::size_t i = lo;
    for (; i < hi && i % 8 != 0; ++i) valid[i - lo] = bit(i);
    for (; i + 8 <= hi; i += 8) {
      const unsigned bits = std::to_integer<unsigned>(mask[i / 8]);
      for (unsigned k = 0; k < 8; ++k) valid[i - lo + k] = static_cast<std::uint8_t>((bits >> k) & 1u);
    }
    for (; i < hi; ++i) valid[i - lo] = bit(i);
    if (auto ok = decode_positions(r, frames, range, markers, position_bits, 3, version >= 3, out.markers,
                                   "marker table");
        !ok)
      return ok;
  } else if (auto sec = read_section(r, 3, 0, {}, 3, nullptr); !sec) {
    return std::unexpected(sec.error());
  }
  if (r.remaining() != 0) {
    return fail(ErrorCode::bad_value, at(r.offset()),
                std::to_string(r.remaining()) + " bytes follow the last section");
  }
  return {};
}

}  // namespace signcom::pack
