#pragma once
// The corpus generator's own PRNG (SplitMix64): the same sequence on every platform and standard
// library, unlike the std distributions.

#include <cstdint>

namespace signcom::synth {

class CorpusRng {
 public:
  explicit CorpusRng(std::uint64_t seed) : state_(seed) {}

  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // Uniform in [0, 1).
  float uniform() { return static_cast<float>(next() >> 40) * (1.0f / 16777216.0f); }
  float range(float lo, float hi) { return lo + (hi - lo) * uniform(); }
  double uniform_d() { return static_cast<double>(uniform()); }
  double range_d(double lo, double hi) { return lo + (hi - lo) * uniform_d(); }
  // Integer in [0, n).
  std::uint32_t below(std::uint32_t n) { return static_cast<std::uint32_t>((next() >> 32) % n); }
  // Approximately normal (Irwin-Hall sum of 4 uniforms, scaled to unit variance).
  float gauss() { return (uniform() + uniform() + uniform() + uniform() - 2.0f) * 1.7320508f; }
  // A generator for an independent stream derived from this one.
  CorpusRng fork() { return CorpusRng(next()); }

 private:
  std::uint64_t state_;
};

}  // namespace signcom::synth
