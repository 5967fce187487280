#pragma once
// Bonds: a flat edge list (structure of arrays) plus, per particle, the list of its bonds.
//
// A bond joins particles i < j with a central spring and dashpot acting in tension and
// compression: F = k delta + c delta_dot along the line of centres, delta = (r_i + r_j) - |x_i -
// x_j| (negative: a gap). The reference length is the touching distance r_i + r_j, not the
// distance at bonding, so a packing bonded with overlaps keeps its internal prestress (the seed:
// sigma(eps = 0) != 0 in its Fig. 1). While a bond is intact, its pair is excluded from the
// contact loop; once broken, the pair interacts through the repulsive contact law.
#include <bdem/core/error.hpp>
#include <bdem/core/types.hpp>

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

namespace bdem {

/// Why a bond broke.
enum class BreakMode : std::uint8_t { tension = 0, compression = 1, shear = 2 };  ///< shear: ShearBondStore only

/// One entry of the break log.
struct BreakEvent {
  double time;                ///< s
  std::size_t step;           ///< steps taken when it broke: n for a break found in the n-th step() (time = n dt), 0 before the first step
  Eigen::Vector3d position;   ///< midpoint between the two centres, m
  BreakMode mode;
  Index i, j;                 ///< the two particles (i < j)
  std::int32_t group;         ///< group id of the bond (e.g. the stone), -1 if none
  double force;               ///< spring force at breakage, N (> 0 compression, < 0 tension; shear: |k_t xi|)
  double strength;            ///< the strength it exceeded, N (shear: the Mohr-Coulomb limit then)
};

template <class S>
class BondStore {
 public:
  using scalar = S;
  static constexpr bool enabled = true;
  static constexpr bool shear = false;  ///< central bonds (ShearBondStore adds a tangential spring)

  std::vector<Index> i, j;             ///< endpoints, i < j
  std::vector<S> stiffness;            ///< k, N/m
  std::vector<S> damping;              ///< dashpot coefficient c, N s/m
  std::vector<S> tensile_strength;     ///< N (> 0), undamaged
  std::vector<S> compressive_strength; ///< N (> 0), undamaged
  std::vector<std::uint8_t> alive;     ///< 1 intact, 0 broken
  std::vector<std::uint8_t> breakable; ///< 0 for cluster bonds, which never break
  std::vector<std::int32_t> group;     ///< group id (stone), -1 if none
  /// Optional per-bond rest length (m). Empty (the seed's model): every bond is measured from the
  /// touching distance r_i + r_j, which keeps the packing's prestress. With size() entries, bond
  /// b acts with delta = rest_length[b] - |x_i - x_j|: bonds made across a small gap (or made
  /// stress-free) need this, see scenes/rock_test.hpp and docs/design.md.
  std::vector<S> rest_length;

  /// Rest length of bond b whose particles' radii sum to rsum (m).
  [[nodiscard]] S reference(std::size_t b, S rsum) const { return rest_length.size() == i.size() ? rest_length[b] : rsum; }

  [[nodiscard]] std::size_t size() const { return i.size(); }
  [[nodiscard]] std::size_t alive_count() const {
    return static_cast<std::size_t>(std::count(alive.begin(), alive.end(), std::uint8_t{1}));
  }

  /// Adds a bond between particles a != b (order free), returns its index.
  std::size_t add(Index a, Index b, S k, S c, S tensile, S compressive, bool can_break = true, std::int32_t grp = -1) {
    if (a == b) throw InvalidParameter("a bond needs two different particles (got " + std::to_string(a) + " twice)");
    require_positive("bond stiffness", k, "N/m");
    if (!(c >= 0)) throw_invalid("bond damping", double(c), ">= 0", "N s/m");
    require_positive("bond tensile strength", tensile, "N");
    require_positive("bond compressive strength", compressive, "N");
    i.push_back(std::min(a, b));
    j.push_back(std::max(a, b));
    stiffness.push_back(k);
    damping.push_back(c);
    tensile_strength.push_back(tensile);
    compressive_strength.push_back(compressive);
    alive.push_back(1);
    breakable.push_back(can_break ? 1 : 0);
    group.push_back(grp);
    finalized_ = false;
    return size() - 1;
  }

  /// Builds the per-particle incidence lists for n particles and the bond counts; called by the
  /// Simulator. Bonds of a particle are listed in increasing bond index.
  void finalize(std::size_t n) {
    for (std::size_t b = 0; b < size(); ++b)
      if (i[b] >= n || j[b] >= n) throw InvalidParameter("bond " + std::to_string(b) + " refers to a particle beyond the system size");
    start_.assign(n + 1, 0);
    for (std::size_t b = 0; b < size(); ++b) {
      ++start_[i[b] + 1];
      ++start_[j[b] + 1];
    }
    for (std::size_t p = 0; p < n; ++p) start_[p + 1] += start_[p];
    incident_.resize(start_[n]);
    std::vector<Index> fill(start_.begin(), start_.end() - 1);
    slot_.resize(2 * size());
    for (std::size_t b = 0; b < size(); ++b) {
      slot_[2 * b] = fill[i[b]];
      incident_[fill[i[b]]++] = static_cast<Index>(b << 1);        // side 0: particle is i
      slot_[2 * b + 1] = fill[j[b]];
      incident_[fill[j[b]]++] = static_cast<Index>((b << 1) | 1u);  // side 1: particle is j
    }
    count0_.assign(n, 0);
    count_.assign(n, 0);
    for (std::size_t b = 0; b < size(); ++b) {
      ++count0_[i[b]];
      ++count0_[j[b]];
      if (alive[b]) {
        ++count_[i[b]];
        ++count_[j[b]];
      }
    }
    if (size() >= (std::size_t(1) << 31)) throw Error("too many bonds");
    finalized_ = true;
  }
  [[nodiscard]] bool finalized() const { return finalized_; }

  /// Calls f(bond index, side) for every bond of particle p (side 0: p is the bond's i).
  template <class F>
  void for_each_bond_of(Index p, F&& f) const {
    for (Index k = start_[p]; k < start_[p + 1]; ++k) f(incident_[k] >> 1, incident_[k] & 1u);
  }

  /// The incidence entries of particle p are [incidence_begin(p), incidence_end(p)), in the
  /// order for_each_bond_of visits them; slot(b, side) is the entry of bond b at its particle i
  /// (side 0) or j (side 1). Lets per-entry data be summed per particle in one contiguous pass.
  [[nodiscard]] Index incidence_begin(Index p) const { return start_[p]; }
  [[nodiscard]] Index incidence_end(Index p) const { return start_[p + 1]; }
  [[nodiscard]] std::size_t incidence_size() const { return incident_.size(); }
  [[nodiscard]] Index slot(std::size_t b, Index side) const { return slot_[2 * b + side]; }
  /// slot(b, side) is slots()[2 b + side] (for loops over all bonds).
  [[nodiscard]] const Index* slots() const { return slot_.data(); }

  /// True while an intact bond joins p and q: such pairs are skipped by the contact loop.
  [[nodiscard]] bool excluded(Index p, Index q) const {
    for (Index k = start_[p]; k < start_[p + 1]; ++k) {
      const Index b = incident_[k] >> 1;
      if (alive[b] && (i[b] == q || j[b] == q)) return true;
    }
    return false;
  }
  /// Changes whenever a bond breaks: neighbor lists that filter bonded pairs rebuild unless they
  /// were handed the broken pairs (VerletList::pairs_unbonded, called by the Simulator).
  [[nodiscard]] std::size_t version() const { return breaks_; }

  /// Intact bonds of particle p now and at bonding.
  [[nodiscard]] int count(Index p) const { return count_[p]; }
  [[nodiscard]] int initial_count(Index p) const { return count0_[p]; }

  /// Marks bond b broken and updates the counts (before finalize() the counts do not exist
  /// yet; finalize counts the bonds that are alive then, and every bond as initial).
  void kill(std::size_t b) {
    if (b >= size()) throw InvalidParameter("kill: bond " + std::to_string(b) + " out of range (" + std::to_string(size()) + " bonds)");
    if (!alive[b]) return;
    alive[b] = 0;
    if (finalized_) {
      --count_[i[b]];
      --count_[j[b]];
    }
    ++breaks_;
  }

  /// Renames the endpoints after the particles were reordered (particle p is now
  /// new_of_old[p], see generate/spatial_order.hpp) and sorts the bonds by (i, j), each bond
  /// keeping all its properties and state. Returns the old index of each bond in the new order.
  /// The incidence lists are dropped (finalize() again, as the Simulator does).
  std::vector<std::size_t> remap_particles(const std::vector<Index>& new_of_old) {
    const std::size_t n = size();
    for (std::size_t b = 0; b < n; ++b) {
      if (i[b] >= new_of_old.size() || j[b] >= new_of_old.size())
        throw InvalidParameter("remap_particles: bond " + std::to_string(b) + " refers to a particle beyond the map (" +
                               std::to_string(new_of_old.size()) + " entries)");
      const Index a = new_of_old[i[b]], c = new_of_old[j[b]];
      i[b] = std::min(a, c);
      j[b] = std::max(a, c);
    }
    std::vector<std::size_t> order(n);
    for (std::size_t b = 0; b < n; ++b) order[b] = b;
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t c) { return i[a] != i[c] ? i[a] < i[c] : j[a] < j[c]; });
    auto apply = [&](auto& v) {
      if (v.size() != n) return;  // an empty optional array (rest_length)
      std::remove_reference_t<decltype(v)> out;
      out.reserve(n);
      for (std::size_t b : order) out.push_back(v[b]);
      v = std::move(out);
    };
    apply(i); apply(j); apply(stiffness); apply(damping); apply(tensile_strength); apply(compressive_strength);
    apply(alive); apply(breakable); apply(group); apply(rest_length);
    start_.assign(1, 0);
    incident_.clear();
    slot_.clear();
    count0_.clear();
    count_.clear();
    finalized_ = false;
    return order;
  }

  // ---- checkpoint hooks (core/state_hooks.hpp): the edge list, damage state and the break
  // counter (version(), which the Verlet lists compare); the incidence lists are rebuilt by
  // finalize(), which the Simulator calls after read_state. ----
  template <class W>
  void write_state(W& w) const {
    w.put(i); w.put(j); w.put(stiffness); w.put(damping); w.put(tensile_strength); w.put(compressive_strength);
    w.put(alive); w.put(breakable); w.put(group); w.put(rest_length);
    w.put(static_cast<std::uint64_t>(breaks_));
    w.put(finalized_);
  }
  template <class R>
  void read_state(R& r) {
    r.get(i); r.get(j); r.get(stiffness); r.get(damping); r.get(tensile_strength); r.get(compressive_strength);
    r.get(alive); r.get(breakable); r.get(group); r.get(rest_length);
    breaks_ = static_cast<std::size_t>(r.template get<std::uint64_t>());
    r.get(finalized_);
    const std::size_t n = i.size();
    if (j.size() != n || stiffness.size() != n || damping.size() != n || tensile_strength.size() != n ||
        compressive_strength.size() != n || alive.size() != n || breakable.size() != n || group.size() != n ||
        (!rest_length.empty() && rest_length.size() != n))
      throw Error("checkpoint: the bond arrays have different lengths (corrupted bonds section)");
    start_.assign(1, 0);
    incident_.clear();
    slot_.clear();
    count0_.clear();
    count_.clear();
  }

 private:
  std::vector<Index> start_{0}, incident_, slot_;
  std::vector<int> count0_, count_;
  std::size_t breaks_ = 0;
  bool finalized_ = false;
};

/// No bonds at all: the bond phase and the contact exclusion compile to nothing.
struct NoBonds {
  static constexpr bool enabled = false;
  static constexpr bool shear = false;
  [[nodiscard]] static constexpr bool excluded(Index, Index) { return false; }
  [[nodiscard]] static constexpr std::size_t version() { return 0; }
  [[nodiscard]] static constexpr std::size_t size() { return 0; }
};

}  // namespace bdem
