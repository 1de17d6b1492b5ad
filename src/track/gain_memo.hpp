#pragma once
// The Kalman gains already computed, by covariance (internal to the tracker's motion stage).

#include <array>
#include <bit>
#include <cstdint>
#include <cstring>
#include <vector>

namespace mot3d::track_detail {

/// The Kalman gains already computed, by covariance. A covariance evolves the same way whatever the
/// measurements (predict adds Q, update depends on P, H and R alone), so tracks with the same history of
/// hits and misses since birth share their P bit for bit: on KITTI val Car 36,770 updates see 6,323
/// distinct ones. A hit costs a hash and a compare of P's bits instead of the factorisation and the four
/// Joseph products, and returns exactly the computed Gain. Bounded (a tracker is made per sequence, and a
/// large table costs more in fresh pages than it saves): beyond kCapacity covariances new ones
/// are computed and not kept.
template <typename Filter>
class GainMemo {
 public:
  using StateCov = typename Filter::StateCov;
  using Gain = typename Filter::Gain;

  /// The Gain for covariance p, or nullptr when Filter::gain fails for it.
  const Gain* find(const StateCov& p, const typename Filter::Sensor& sensor) {
    const std::uint64_t h = hash(p);
    std::size_t slot = static_cast<std::size_t>(h) & (kSlots - 1);
    if (slots_.empty()) {
      slots_.assign(kSlots, -1);
      entries_.reserve(kCapacity);  // grown by doubling, it touched twice the pages and copied every entry
    }
    for (; slots_[slot] >= 0; slot = (slot + 1) & (kSlots - 1)) {
      const Entry& e = entries_[static_cast<std::size_t>(slots_[slot])];
      if (e.hash == h && std::memcmp(e.p.data(), p.data(), sizeof(double) * StateCov::SizeAtCompileTime) == 0) {
        return e.ok ? &e.gain : nullptr;
      }
    }
    if (entries_.size() >= kCapacity) {
      return Filter::gain(p, sensor, scratch_) ? &scratch_ : nullptr;
    }
    Entry& e = entries_.emplace_back();
    e.hash = h;
    e.p = p;
    e.ok = Filter::gain(p, sensor, e.gain);
    slots_[slot] = static_cast<int>(entries_.size() - 1);
    return e.ok ? &e.gain : nullptr;
  }

 private:
  static constexpr std::size_t kCapacity = 512;  // about 1.1 MB; young tracks share the most covariances
  static constexpr std::size_t kSlots = 1024;    // a power of two, at least twice kCapacity

  struct Entry {
    std::uint64_t hash = 0;
    StateCov p;
    Gain gain;
    bool ok = false;
  };

  /// The diagonal's bits in two lanes: ten words tell covariances apart as well as a hundred (histories
  /// differ in every variance), at a tenth of the cost. (Any hash would do: a hit is confirmed bit for bit.)
  static std::uint64_t hash(const StateCov& p) noexcept {
    std::array<std::uint64_t, 2> h{0x243F6A8885A308D3ULL, 0x13198A2E03707344ULL};
    for (int i = 0; i < StateCov::RowsAtCompileTime; ++i) {
      std::uint64_t& lane = h[static_cast<std::size_t>(i & 1)];
      lane = (lane ^ std::bit_cast<std::uint64_t>(p(i, i))) * 0x9E3779B97F4A7C15ULL;
      lane ^= lane >> 29;
    }
    const std::uint64_t out = (h[0] ^ (h[0] >> 31) ^ h[1]) * 0xBF58476D1CE4E5B9ULL;
    return out ^ (out >> 29);
  }

  std::vector<int> slots_;  // index into entries_, -1 for empty
  std::vector<Entry> entries_;
  Gain scratch_;
};

}  // namespace mot3d::track_detail
