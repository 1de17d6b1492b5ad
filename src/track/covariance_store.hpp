#pragma once
// The covariances that tracks share, with their predictions and Kalman gains (internal to the tracker).

#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

namespace mot3d::track_detail {

/// Covariances held once for all the tracks whose covariances are equal bit for bit. Under a linear motion
/// model a covariance evolves the same way whatever the measurements (predict gives F P F^T + Q, an update
/// depends on P, H and R alone), so tracks with the same history of hits and misses since birth have the
/// same P: on KITTI val Car 36,770 updates see 6,323 distinct ones. A node is one such covariance, with its
/// two successors found once: the node one step of prediction leads to, and the Kalman gain with the node
/// an update leads to. A track on a node then predicts and updates its covariance by following an index,
/// and only its state is computed; every node is made by the filter's own functions from its
/// predecessor's bits, so the covariances are the ones each track would compute. New covariances are
/// looked up by their bits first (hash-consing), so histories that meet share one node from there on.
///
/// Bounded (a large table costs more in fresh pages than it saves): beyond kCapacity nodes no covariance
/// is added, and a track whose next covariance is not held keeps a private one (kNone) until an update
/// meets a covariance that is. The nodes outlive Tracker::reset: a pipeline's tracker reset for its next
/// sequence meets the young histories' covariances, the most shared, again (on KITTI val Car through the
/// CLI that beat both a store cleared at each reset and larger stores, whose fresh pages cost more than
/// their hits saved).
///
/// Contract: successors are only asked for under one transition and one sensor, the owner's (a node's
/// cached successors are theirs).
template <typename Filter>
class CovarianceStore {
 public:
  using StateCov = typename Filter::StateCov;
  using GainMatrix = decltype(typename Filter::Gain{}.k);
  static constexpr int kNone = -1;  ///< no node: the covariance is held by the track itself

  /// The node of covariance p, added when it is new; kNone when it is not held and the store is full.
  int intern(const StateCov& p) {
    if (slots_.empty()) slots_.assign(kSlots, kNone);
    if (nodes_.capacity() < kCapacity) {  // grown by doubling, they touched twice the pages and copied each node
      nodes_.reserve(kCapacity);
      gains_.reserve(kCapacity);
    }
    const std::uint64_t h = hash(p);
    std::size_t slot = static_cast<std::size_t>(h) & (kSlots - 1);
    for (; slots_[slot] != kNone; slot = (slot + 1) & (kSlots - 1)) {
      const Node& n = nodes_[static_cast<std::size_t>(slots_[slot])];
      if (n.hash == h && std::memcmp(n.p.data(), p.data(), sizeof(double) * StateCov::SizeAtCompileTime) == 0) {
        return slots_[slot];
      }
    }
    if (nodes_.size() >= kCapacity) return kNone;
    Node& n = nodes_.emplace_back();
    n.p = p;
    n.hash = h;
    slots_[slot] = static_cast<int>(nodes_.size() - 1);
    return slots_[slot];
  }

  [[nodiscard]] const StateCov& p(int node) const noexcept { return nodes_[static_cast<std::size_t>(node)].p; }

  /// The node one step of `transition` leads from `node` to; kNone when that covariance is not held.
  int predicted(int node, const typename Filter::Transition& transition) {
    if (const int next = nodes_[static_cast<std::size_t>(node)].predicted; next != kUnknown) return next;
    StateCov p = this->p(node);
    Filter::predict_covariance(transition, p);
    const int next = intern(p);  // kNone for good: nothing is added to a full store
    nodes_[static_cast<std::size_t>(node)].predicted = next;
    return next;
  }

  /// An update of `node`'s covariance under `sensor`: the gain, and the node of the covariance after it
  /// (kNone when that is not held: the caller computes the update itself). gain is nullptr when
  /// Filter::gain fails for the covariance (an update leaves the filter as it is).
  struct Update {
    const GainMatrix* gain = nullptr;
    int next = kNone;
  };
  Update updated(int node, const typename Filter::Sensor& sensor) {
    Node& n = nodes_[static_cast<std::size_t>(node)];
    if (n.gain == kUnknown) {
      typename Filter::Gain g;
      const bool ok = Filter::gain(n.p, sensor, g);
      if (ok) gains_.push_back(g.k);
      const int next = ok ? intern(g.p) : kNone;  // may move nodes_: n is not used after it
      Node& m = nodes_[static_cast<std::size_t>(node)];
      m.gain = ok ? static_cast<int>(gains_.size() - 1) : kFailed;
      m.updated = next;
    }
    const Node& m = nodes_[static_cast<std::size_t>(node)];
    if (m.gain == kFailed) return {};
    return {&gains_[static_cast<std::size_t>(m.gain)], m.updated};
  }

 private:
  static constexpr std::size_t kCapacity = 1024;  // nodes of 0.8 KB: about the memory of the gain memo it replaced
  static constexpr std::size_t kSlots = 2048;     // a power of two, at least twice kCapacity
  static constexpr int kUnknown = -2;             // a successor not computed yet
  static constexpr int kFailed = -3;              // Node::gain: Filter::gain failed

  struct Node {
    StateCov p;
    std::uint64_t hash = 0;
    int predicted = kUnknown;  ///< the node after one step of prediction (kNone: not held)
    int gain = kUnknown;       ///< index into gains_, kUnknown or kFailed
    int updated = kNone;       ///< the node after an update, when gain >= 0 (kNone: not held)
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

  std::vector<int> slots_;  // index into nodes_, kNone for empty
  std::vector<Node> nodes_;
  std::vector<GainMatrix> gains_;
};

}  // namespace mot3d::track_detail
