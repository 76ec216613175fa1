#pragma once
// A small, fully specified random stream (SplitMix64 + Box–Muller) so that a seed gives the
// same numbers on every platform and standard library; std::normal_distribution does not.
#include <cmath>
#include <cstdint>

namespace rpbc::campaign {

class RandomStream {
 public:
  explicit RandomStream(std::uint64_t seed) : state_(seed) {}
  // The seed of sample `index` of a campaign with `master_seed`: a function of both alone,
  // so a sample's numbers do not depend on threads, shards or the order of the work.
  static std::uint64_t sample_seed(std::uint64_t master_seed, std::uint64_t index) {
    RandomStream mix(master_seed ^ (0x9E3779B97F4A7C15ULL * (index + 1)));
    return mix.next_u64() ^ index;
  }
  static RandomStream for_sample(std::uint64_t master_seed, std::uint64_t index) {
    return RandomStream(sample_seed(master_seed, index));
  }

  std::uint64_t next_u64() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  // Uniform in (0, 1): 53 random bits, never exactly 0 or 1.
  double uniform() { return (static_cast<double>(next_u64() >> 11) + 0.5) * 0x1.0p-53; }
  // Uniform in (−1, 1).
  double symmetric_uniform() { return 2.0 * uniform() - 1.0; }
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = uniform(), u2 = uniform();
    const double radius = std::sqrt(-2.0 * std::log(u1)), angle = 2.0 * M_PI * u2;
    spare_ = radius * std::sin(angle);
    has_spare_ = true;
    return radius * std::cos(angle);
  }

 private:
  std::uint64_t state_;
  double spare_ = 0;
  bool has_spare_ = false;
};

}  // namespace rpbc::campaign
