#pragma once
// Checkpoint and restart: the whole state of a Simulator (and any sections a scene adds) in
// one versioned binary file, from which a run continues bit for bit.
//
//   bdem::io::CheckpointSections extra;                    // the scene's own state, optional
//   extra.add("my_scene/loop").put(step_target);
//   bdem::io::save_checkpoint("out/checkpoint-1000.bin", sim, extra);   // atomic
//   ...
//   Sim sim2(bdem::System<double>{}, parts);               // any Simulator of the same Config
//   auto extra2 = bdem::io::load_checkpoint("out/checkpoint-1000.bin", sim2);
//   auto r = extra2.reader("my_scene/loop");  r.get(step_target);
//
// File layout (native byte order, which the header records):
//   8 bytes   magic "BDEMCKPT"
//   u32       format version (checkpoint_format_version)
//   u32       byte-order mark 0x01020304
//   u32       size of the Simulator's scalar in bytes (4 float, 8 double)
//   u64 + n   config fingerprint: text naming the scalar, the rotation flag and every policy
//             type of the Config (checkpoint_fingerprint<Sim>()); a checkpoint is only read by
//             a Simulator of the same fingerprint
//   u64       number of sections, then per section: u64 name length, name, u64 payload
//             length, payload. The Simulator's sections are named "bdem/<part>" (see
//             Simulator::write_state); a scene's own sections keep the names it gave them.
//   u64       FNV-1a 64 checksum of every byte before it
// Values inside a section: arithmetic types and enums in their native size, Eigen fixed-size
// vectors as their coefficients, strings and std::vector as a u64 count then the elements.
//
// Writing goes to a temporary file renamed onto the target only when complete (AtomicFile),
// so a crash or a signal never leaves a half-written checkpoint. Reading checks, in this order:
// the file exists and is readable, the magic, the format version, the byte order, the scalar
// size, the fingerprint, then the checksum and the section lengths (truncated or corrupted
// file); every failure throws CheckpointError (a bdem::Error) naming the file and the problem.
// The Simulator is only changed when the whole checkpoint was read successfully.
//
// Version policy: checkpoint_format_version changes whenever the layout of any section
// changes (a new field in a policy's write_state included); a build reads only its own
// version and says so ("checkpoint format version X, this build reads Y"). Checkpoints are
// for restarting runs with the same build, not for archiving results.
#include <bdem/core/error.hpp>
#include <bdem/io/atomic_file.hpp>

#include <Eigen/Core>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <string>
#include <string_view>
#include <type_traits>
#include <typeinfo>
#include <utility>
#include <vector>

namespace bdem::io {

/// A checkpoint cannot be read (missing, truncated, corrupted, other version or config) or
/// written.
class CheckpointError : public Error {
 public:
  using Error::Error;
};

/// The layout version this build writes and reads.
inline constexpr std::uint32_t checkpoint_format_version = 2;
inline constexpr char checkpoint_magic[8] = {'B', 'D', 'E', 'M', 'C', 'K', 'P', 'T'};

namespace detail {

template <class T>
inline constexpr bool ckpt_plain_v = std::is_arithmetic_v<T> || std::is_enum_v<T>;

template <class T>
struct ckpt_eigen_fixed : std::false_type {};
template <class S, int R, int C, int O, int MR, int MC>
  requires(R > 0 && C > 0 && std::is_arithmetic_v<S>)
struct ckpt_eigen_fixed<Eigen::Matrix<S, R, C, O, MR, MC>> : std::true_type {};

inline std::uint64_t fnv1a(const char* data, std::size_t n, std::uint64_t h = 14695981039346656037ull) {
  for (std::size_t k = 0; k < n; ++k) {
    h ^= static_cast<unsigned char>(data[k]);
    h *= 1099511628211ull;
  }
  return h;
}

/// Readable name of a type (the compiler's spelling), for the config fingerprint.
template <class T>
std::string type_name() {
#if defined(__clang__) || defined(__GNUC__)
  const std::string_view p = __PRETTY_FUNCTION__;
  const auto b = p.find("T = ");
  if (b != std::string_view::npos) {
    const auto e = p.find_first_of(";]", b + 4);
    return std::string(p.substr(b + 4, e == std::string_view::npos ? std::string_view::npos : e - b - 4));
  }
#endif
  return typeid(T).name();
}

}  // namespace detail

/// Appends values to a byte buffer (one section of a checkpoint).
class StateWriter {
 public:
  explicit StateWriter(std::vector<char>& out) : out_(&out) {}

  template <class T>
    requires detail::ckpt_plain_v<T>
  void put(const T& v) {
    raw(&v, sizeof v);
  }
  template <class M>
    requires detail::ckpt_eigen_fixed<M>::value
  void put(const M& m) {
    raw(m.data(), sizeof(typename M::Scalar) * std::size_t(M::SizeAtCompileTime));
  }
  void put(const std::string& s) {
    put(static_cast<std::uint64_t>(s.size()));
    raw(s.data(), s.size());
  }
  void put(const char* s) { put(std::string(s)); }
  template <class T>
  void put(const std::vector<T>& v) {
    put(static_cast<std::uint64_t>(v.size()));
    if constexpr (detail::ckpt_plain_v<T>) {
      if (!v.empty()) raw(v.data(), v.size() * sizeof(T));
    } else {
      for (const T& e : v) put(e);
    }
  }
  /// Raw bytes (no length prefix).
  void raw(const void* p, std::size_t n) {
    const auto* c = static_cast<const char*>(p);
    out_->insert(out_->end(), c, c + n);
  }

 private:
  std::vector<char>* out_;
};

/// Reads values back from one section, in the order they were written. Reading past the end
/// throws CheckpointError naming the section.
class StateReader {
 public:
  StateReader(std::string section, const char* data, std::size_t size)
      : name_(std::move(section)), p_(data), n_(size) {}

  template <class T>
    requires detail::ckpt_plain_v<T>
  void get(T& v) {
    raw(&v, sizeof v);
  }
  template <class M>
    requires detail::ckpt_eigen_fixed<M>::value
  void get(M& m) {
    raw(m.data(), sizeof(typename M::Scalar) * std::size_t(M::SizeAtCompileTime));
  }
  void get(std::string& s) {
    const std::uint64_t len = count(1);
    s.assign(p_ + pos_, p_ + pos_ + len);
    pos_ += len;
  }
  template <class T>
  void get(std::vector<T>& v) {
    if constexpr (detail::ckpt_plain_v<T>) {
      const std::uint64_t len = count(sizeof(T));
      v.resize(len);
      if (len) raw(v.data(), len * sizeof(T));
    } else if constexpr (detail::ckpt_eigen_fixed<T>::value) {
      const std::uint64_t len = count(sizeof(typename T::Scalar) * std::size_t(T::SizeAtCompileTime));
      v.resize(len);
      for (auto& e : v) get(e);
    } else {
      const std::uint64_t len = count(1);
      v.clear();
      for (std::uint64_t k = 0; k < len; ++k) {
        T e{};
        get(e);
        v.push_back(std::move(e));
      }
    }
  }
  /// Returns the next value of type T.
  template <class T>
  T get() {
    T v{};
    get(v);
    return v;
  }
  void raw(void* dst, std::size_t n) {
    if (n > n_ - pos_) short_of(n);
    if (n) std::memcpy(dst, p_ + pos_, n);
    pos_ += n;
  }

  [[nodiscard]] std::size_t remaining() const { return n_ - pos_; }
  [[nodiscard]] const std::string& name() const { return name_; }
  /// Throws unless every byte of the section was read (a layout mismatch).
  void expect_end() const {
    if (pos_ != n_)
      throw CheckpointError("checkpoint section '" + name_ + "' has " + std::to_string(n_ - pos_) +
                            " bytes more than this build reads (layout mismatch)");
  }

 private:
  /// Reads a u64 element count and checks that count * min_bytes bytes can follow.
  std::uint64_t count(std::size_t min_bytes) {
    const auto len = get<std::uint64_t>();
    if (min_bytes > 0 && len > remaining() / min_bytes) short_of(std::size_t(-1));
    return len;
  }
  [[noreturn]] void short_of(std::size_t n) const {
    std::string need = n == std::size_t(-1) ? std::string("more") : std::to_string(n);
    throw CheckpointError("checkpoint section '" + name_ + "' is truncated: needs " + need + " bytes at offset " +
                          std::to_string(pos_) + ", has " + std::to_string(n_ - pos_));
  }

  std::string name_;
  const char* p_;
  std::size_t n_;
  std::size_t pos_ = 0;
};

/// Named sections of a checkpoint, in insertion order. A scene uses one to add its own state
/// (loop counters, parameters, RNG state) to the Simulator's; names starting with "bdem/"
/// are reserved for the library.
class CheckpointSections {
 public:
  /// Starts a new section and returns a writer for it. Throws if the name is taken or empty.
  StateWriter add(const std::string& name) {
    if (name.empty() || name.rfind("bdem/", 0) == 0)
      throw Error("checkpoint section name '" + name + "' is empty or reserved (bdem/...)");
    return add_section(name);
  }
  [[nodiscard]] bool has(const std::string& name) const { return find(name) != nullptr; }
  /// Reader of section `name`; throws CheckpointError naming it if absent.
  [[nodiscard]] StateReader reader(const std::string& name) const {
    const auto* s = find(name);
    if (!s) throw CheckpointError("checkpoint has no section '" + name + "'");
    return StateReader(name, s->second.data(), s->second.size());
  }
  [[nodiscard]] const std::deque<std::pair<std::string, std::vector<char>>>& all() const { return sections_; }

  /// Like add() but without the reserved-name check (used by the library itself).
  StateWriter add_section(const std::string& name) {
    if (has(name)) throw Error("checkpoint section '" + name + "' added twice");
    sections_.emplace_back(name, std::vector<char>{});
    return StateWriter(sections_.back().second);
  }

 private:
  [[nodiscard]] const std::pair<std::string, std::vector<char>>* find(const std::string& name) const {
    for (const auto& s : sections_)
      if (s.first == name) return &s;
    return nullptr;
  }
  std::deque<std::pair<std::string, std::vector<char>>> sections_;  // a deque: writers stay valid
};

/// Saves a random engine (std::mt19937_64 and every standard engine) as its text state.
template <class Engine>
void put_rng(StateWriter& w, const Engine& rng) {
  std::ostringstream os;
  os << rng;
  w.put(os.str());
}
/// Restores a random engine saved by put_rng.
template <class Engine>
void get_rng(StateReader& r, Engine& rng) {
  std::string text;
  r.get(text);
  std::istringstream is(text);
  Engine e;
  is >> e;
  if (is.fail()) throw CheckpointError("checkpoint section '" + r.name() + "': malformed random engine state");
  rng = e;
}

/// The config fingerprint of a Simulator type: scalar, rotation flag and every policy type.
template <class Sim>
std::string checkpoint_fingerprint() {
  using detail::type_name;
  std::string s = "scalar=" + type_name<typename Sim::scalar>() + "; rotation=" + (Sim::system_type::has_rotation ? "1" : "0");
  s += "; size_t=" + std::to_string(sizeof(std::size_t));
  s += "; neighbor=" + type_name<typename Sim::neighbor_type>();
  s += "; contact=" + type_name<typename Sim::contact_type>();
  s += "; integrator=" + type_name<typename Sim::integrator_type>();
  s += "; walls=" + type_name<typename Sim::walls_type>();
  s += "; body_force=" + type_name<typename Sim::body_force_type>();
  s += "; bonds=" + type_name<typename Sim::bonds_type>();
  s += "; failure=" + type_name<typename Sim::failure_type>();
  return s;
}

/// The contents of a checkpoint file, as read by read_checkpoint_file.
struct CheckpointFile {
  std::uint32_t version = 0;
  std::uint32_t scalar_size = 0;
  std::string fingerprint;
  CheckpointSections sections;  ///< every section, the Simulator's ("bdem/...") included
};

namespace detail {

inline std::string scalar_name(std::uint32_t bytes) {
  return bytes == 4 ? "float" : bytes == 8 ? "double" : bytes == 16 ? "long double" : "unknown";
}

inline void write_checkpoint_bytes(const std::filesystem::path& path, std::uint32_t scalar_size, const std::string& fingerprint,
                                   const std::vector<const CheckpointSections*>& parts) {
  std::vector<char> buf;
  StateWriter w(buf);
  w.raw(checkpoint_magic, sizeof checkpoint_magic);
  w.put(checkpoint_format_version);
  w.put(std::uint32_t{0x01020304});
  w.put(scalar_size);
  w.put(fingerprint);
  std::uint64_t count = 0;
  for (const auto* p : parts) count += p->all().size();
  w.put(count);
  for (const auto* p : parts)
    for (const auto& [name, bytes] : p->all()) {
      w.put(name);
      w.put(static_cast<std::uint64_t>(bytes.size()));
      w.raw(bytes.data(), bytes.size());
    }
  w.put(fnv1a(buf.data(), buf.size()));
  try {
    write_file_atomically(path, [&](std::ostream& os) { os.write(buf.data(), static_cast<std::streamsize>(buf.size())); });
  } catch (const CheckpointError&) {
    throw;
  } catch (const Error& e) {
    throw CheckpointError(std::string("cannot write checkpoint: ") + e.what());
  }
}

}  // namespace detail

/// Reads and checks a checkpoint file without a Simulator: header, checksum and sections.
/// If `expected_scalar_size` is non-zero and `expected_fingerprint` non-empty, they are
/// checked right after the version (so that the message names the first mismatch).
inline CheckpointFile read_checkpoint_file(const std::filesystem::path& path, std::uint32_t expected_scalar_size = 0,
                                           const std::string& expected_fingerprint = {}) {
  const std::string where = "checkpoint '" + path.string() + "'";
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw CheckpointError("cannot read " + where + ": no such file");
  if (!std::filesystem::is_regular_file(path, ec)) throw CheckpointError("cannot read " + where + ": not a regular file");
  std::vector<char> buf;
  {
    errno = 0;
    std::ifstream in(path, std::ios::binary);
    if (!in) throw CheckpointError("cannot read " + where + ": " + io::detail::errno_text(errno, "cannot open"));
    buf.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    if (in.bad()) throw CheckpointError("cannot read " + where + ": read error");
  }
  const std::size_t header = sizeof checkpoint_magic + 3 * sizeof(std::uint32_t);
  if (buf.size() < sizeof checkpoint_magic && !buf.empty() && std::memcmp(buf.data(), checkpoint_magic, buf.size()) == 0)
    throw CheckpointError(where + " is truncated (" + std::to_string(buf.size()) + " bytes, shorter than the header)");
  if (buf.size() < sizeof checkpoint_magic || std::memcmp(buf.data(), checkpoint_magic, sizeof checkpoint_magic) != 0)
    throw CheckpointError(where + " is not a bdem checkpoint (bad magic: the file does not start with 'BDEMCKPT')");
  if (buf.size() < header) throw CheckpointError(where + " is truncated (" + std::to_string(buf.size()) + " bytes, shorter than the header)");
  CheckpointFile f;
  StateReader r("header", buf.data(), buf.size());
  std::uint32_t bom = 0;
  try {
    char magic[8];
    r.raw(magic, sizeof magic);
    r.get(f.version);
    if (f.version != checkpoint_format_version)
      throw CheckpointError(where + ": checkpoint format version " + std::to_string(f.version) + ", this build reads " +
                            std::to_string(checkpoint_format_version));
    r.get(bom);
    if (bom != 0x01020304u) throw CheckpointError(where + " was written on a machine of the other byte order");
    r.get(f.scalar_size);
    if (expected_scalar_size != 0 && f.scalar_size != expected_scalar_size)
      throw CheckpointError(where + " holds a simulation in " + std::to_string(f.scalar_size) + "-byte scalars (" +
                            detail::scalar_name(f.scalar_size) + "); this simulator uses " +
                            std::to_string(expected_scalar_size) + "-byte scalars (" +
                            detail::scalar_name(expected_scalar_size) + ")");
    r.get(f.fingerprint);
    if (!expected_fingerprint.empty() && f.fingerprint != expected_fingerprint)
      throw CheckpointError(where + " was written by a simulator of another config: file has '" + f.fingerprint +
                            "', this simulator is '" + expected_fingerprint + "'");
  } catch (const CheckpointError& e) {
    if (std::string_view(e.what()).find("section 'header' is truncated") != std::string_view::npos)
      throw CheckpointError(where + " is truncated (inside the header)");
    throw;
  }
  if (buf.size() < sizeof(std::uint64_t) + header)
    throw CheckpointError(where + " is truncated (no checksum)");
  const std::size_t body = buf.size() - sizeof(std::uint64_t);
  std::uint64_t stored = 0;
  std::memcpy(&stored, buf.data() + body, sizeof stored);
  if (detail::fnv1a(buf.data(), body) != stored)
    throw CheckpointError(where + " is truncated or corrupted (checksum mismatch; " + std::to_string(buf.size()) + " bytes)");
  try {
    // the section table: from the end of the parsed header to the checksum
    const std::size_t start = buf.size() - r.remaining();
    StateReader t("section table", buf.data() + start, body - start);
    const auto count = t.get<std::uint64_t>();
    for (std::uint64_t k = 0; k < count; ++k) {
      std::string name;
      t.get(name);
      const auto len = t.get<std::uint64_t>();
      if (len > t.remaining()) throw CheckpointError(where + " is truncated (section '" + name + "')");
      StateWriter w = f.sections.add_section(name);
      std::vector<char> bytes(static_cast<std::size_t>(len));
      t.raw(bytes.data(), bytes.size());
      w.raw(bytes.data(), bytes.size());
    }
    t.expect_end();
  } catch (const CheckpointError& e) {
    const std::string msg = e.what();
    if (msg.rfind(where, 0) == 0) throw;
    throw CheckpointError(where + ": " + msg);
  }
  return f;
}

/// Writes the whole state of `sim`, plus the scene's own sections `extra`, to `path`
/// atomically. Throws CheckpointError if the file cannot be written.
template <class Sim>
void save_checkpoint(const std::filesystem::path& path, const Sim& sim, const CheckpointSections& extra = {}) {
  CheckpointSections own;
  sim.write_state([&](std::string_view name) { return own.add_section("bdem/" + std::string(name)); });
  for (const auto& [name, bytes] : extra.all())
    if (name.rfind("bdem/", 0) == 0) throw CheckpointError("checkpoint section name '" + name + "' is reserved");
  detail::write_checkpoint_bytes(path, sizeof(typename Sim::scalar), checkpoint_fingerprint<Sim>(), {&own, &extra});
}

/// Restores `sim` from a checkpoint written by save_checkpoint with the same Config and
/// returns the scene's own sections. On any error `sim` is left unchanged and
/// CheckpointError (naming the file and the problem) is thrown.
template <class Sim>
CheckpointSections load_checkpoint(const std::filesystem::path& path, Sim& sim) {
  CheckpointFile f = read_checkpoint_file(path, sizeof(typename Sim::scalar), checkpoint_fingerprint<Sim>());
  const std::string where = "checkpoint '" + path.string() + "'";
  auto restore = [&](Sim& target) {
    target.read_state([&](std::string_view name) {
      const std::string full = "bdem/" + std::string(name);
      if (!f.sections.has(full)) throw CheckpointError(where + " has no section '" + full + "'");
      return f.sections.reader(full);
    });
  };
  try {
    if constexpr (std::is_copy_constructible_v<Sim> && std::is_move_assignable_v<Sim>) {
      Sim copy(sim);
      restore(copy);
      sim = std::move(copy);
    } else {
      restore(sim);
    }
  } catch (const CheckpointError& e) {
    const std::string msg = e.what();
    if (msg.rfind(where, 0) == 0) throw;
    throw CheckpointError(where + ": " + msg);
  } catch (const Error& e) {
    throw CheckpointError(where + ": " + e.what());
  }
  CheckpointSections extra;
  for (const auto& [name, bytes] : f.sections.all()) {
    if (name.rfind("bdem/", 0) == 0) continue;
    extra.add_section(name).raw(bytes.data(), bytes.size());
  }
  return extra;
}

}  // namespace bdem::io
