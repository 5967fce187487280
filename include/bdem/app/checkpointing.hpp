#pragma once
// Checkpointing support for the scene programs: --checkpoint-every / --restart flags, file
// naming, and SIGINT / SIGTERM handling that lets a run save a final checkpoint and stop.
//
//   bdem::app::CheckpointOptions ck;
//   bdem::app::add_checkpoint_options(cli, ck);
//   ...parse...
//   if (ck.restarting()) bdem::app::refuse_with_restart(cli, {"--out", "--threads", "--quiet"});
//   bdem::app::install_interrupt_handlers();
//   while (...) {
//     sim.step();
//     if (ck.due(step)) bdem::app::write_checkpoint(out, step, sim, extra);
//     if (bdem::app::interrupt_requested()) {
//       const auto file = bdem::app::write_checkpoint(out, step, sim, extra);
//       std::cerr << bdem::app::interrupt_message("my_scene", step, file);
//       return bdem::app::interrupted_exit_code();
//     }
//   }
//
// The signal handler only stores the signal number in a std::sig_atomic_t (no I/O, nothing
// else is async-signal-safe) and restores the default action, so a second Ctrl-C stops the
// program at once. Checkpoints are written atomically (io/checkpoint.hpp), so even that
// leaves no half-written file, at most a stale "*.tmp.*" next to it.
#include <bdem/app/cli.hpp>
#include <bdem/io/checkpoint.hpp>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <initializer_list>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

namespace bdem::app {

namespace detail {
inline volatile std::sig_atomic_t interrupt_signal_number = 0;

extern "C" inline void bdem_on_interrupt(int sig) {
  interrupt_signal_number = sig;
  std::signal(sig, SIG_DFL);  // a second signal ends the program the usual way
}
}  // namespace detail

/// Installs handlers for SIGINT and SIGTERM that only record the signal (see above). A signal
/// the program was started with ignored (a background job of a script, nohup) stays ignored.
inline void install_interrupt_handlers() {
  for (int sig : {SIGINT, SIGTERM})
    if (std::signal(sig, detail::bdem_on_interrupt) == SIG_IGN) std::signal(sig, SIG_IGN);
}

/// True once SIGINT or SIGTERM arrived after install_interrupt_handlers().
[[nodiscard]] inline bool interrupt_requested() { return detail::interrupt_signal_number != 0; }
/// The signal that arrived (SIGINT, SIGTERM), 0 if none.
[[nodiscard]] inline int interrupt_signal() { return static_cast<int>(detail::interrupt_signal_number); }
/// Forgets a recorded signal (for tests).
inline void clear_interrupt() { detail::interrupt_signal_number = 0; }

[[nodiscard]] inline std::string signal_name(int sig) {
  if (sig == SIGINT) return "SIGINT";
  if (sig == SIGTERM) return "SIGTERM";
  return "signal " + std::to_string(sig);
}
/// Exit status of a program stopped by a signal: 128 + the signal number, as shells report it.
[[nodiscard]] inline int interrupted_exit_code() { return 128 + (interrupt_signal() > 0 ? interrupt_signal() : SIGINT); }

/// FOLDER/checkpoint-STEP.bin
[[nodiscard]] inline std::filesystem::path checkpoint_path(const std::filesystem::path& folder, long long step) {
  return folder / ("checkpoint-" + std::to_string(step) + ".bin");
}

/// The checkpoint-STEP.bin of `folder` with the highest STEP, if any.
[[nodiscard]] inline std::optional<std::filesystem::path> latest_checkpoint(const std::filesystem::path& folder) {
  std::optional<std::filesystem::path> best;
  long long best_step = -1;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(folder, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("checkpoint-", 0) != 0 || name.size() <= 15 || name.substr(name.size() - 4) != ".bin") continue;
    const std::string digits = name.substr(11, name.size() - 15);
    if (digits.empty() || !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) continue;
    const long long s = std::stoll(digits);
    if (s > best_step) best_step = s, best = e.path();
  }
  return best;
}

/// Writes FOLDER/checkpoint-STEP.bin atomically; returns its path.
template <class Sim>
std::filesystem::path write_checkpoint(const std::filesystem::path& folder, long long step, const Sim& sim,
                                       const io::CheckpointSections& extra = {}) {
  const auto file = checkpoint_path(folder, step);
  io::save_checkpoint(file, sim, extra);
  return file;
}

/// "PROGRAM: interrupted by SIGTERM at step N; checkpoint written to 'FILE'; continue with:
/// PROGRAM --restart FILE" (one line).
[[nodiscard]] inline std::string interrupt_message(std::string_view program, long long step, const std::filesystem::path& file) {
  return std::string(program) + ": interrupted by " + signal_name(interrupt_signal()) + " at step " + std::to_string(step) +
         "; checkpoint written to '" + file.string() + "'; continue with: " + std::string(program) + " --restart " +
         file.string() + "\n";
}

/// The flags --checkpoint-every and --restart.
struct CheckpointOptions {
  long long every = 0;   ///< steps between checkpoints, 0 = none (SIGINT/SIGTERM still write one)
  std::string restart;   ///< checkpoint file to continue from, empty = a new run
  [[nodiscard]] bool restarting() const { return !restart.empty(); }
  [[nodiscard]] bool due(long long step) const { return every > 0 && step % every == 0; }
};

inline void add_checkpoint_options(Cli& cli, CheckpointOptions& c) {
  cli.option("--checkpoint-every", c.every, "steps",
             "steps between checkpoints OUT/checkpoint-STEP.bin, 0 = none (SIGINT/SIGTERM always write one)",
             std::pair{0LL, std::numeric_limits<long long>::max()});
  cli.option("--restart", c.restart, "file",
             "continue the run saved in this checkpoint to the end of the original command (parameters come from the checkpoint)");
}

/// With --restart: sets the options the original command left at their defaults to the values
/// its checkpoint saved (Cli::unset_values), before the saved command line is parsed; a
/// checkpoint without them (written before 2026-12-22) gets a warning on stderr.
inline void apply_saved_defaults(Cli& cli, const std::vector<std::string>& resolved) {
  if (resolved.empty())
    std::fprintf(stderr, "%s: warning: the checkpoint does not record the defaults of its run (written before 2026-12-22); "
                 "options its command did not give take the defaults of this build\n", cli.program().c_str());
  cli.apply_values(resolved);
}

/// With --restart, the run's parameters come from the checkpoint: throws CliError naming the
/// first flag given on the command line that is not among `allowed` (plus --restart itself).
inline void refuse_with_restart(const Cli& cli, std::initializer_list<std::string_view> allowed) {
  std::string list;
  for (std::string_view a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
  for (const auto& [flag, value] : cli.values()) {
    if (flag == "--restart" || !cli.was_set(flag)) continue;
    if (std::find(allowed.begin(), allowed.end(), std::string_view(flag)) != allowed.end()) continue;
    throw CliError(flag + " cannot be combined with --restart: a restarted run takes its parameters from the checkpoint"
                   " (allowed with --restart: " + list + ")");
  }
}

/// After a step of a checkpointed run: writes a checkpoint (write(): its path) when `step` is a
/// multiple of `every` > 0; once SIGINT or SIGTERM arrived, returns the final checkpoint (the
/// periodic one if it was just written, else one written now) so the caller can stop; otherwise
/// nothing.
template <class WriteCheckpoint>
std::optional<std::filesystem::path> checkpoint_after_step(long long step, long long every, WriteCheckpoint&& write) {
  std::optional<std::filesystem::path> written;
  if (every > 0 && step % every == 0) written = write();
  if (!interrupt_requested()) return std::nullopt;
  return written ? *written : write();
}

/// With --restart: parses the command line `args` saved in a checkpoint into `cli` (bound to a
/// fresh set of the program's options), the options it did not give set to the values the
/// original run resolved (apply_saved_defaults); the parse's help output is discarded.
inline void parse_saved_command(Cli& cli, const std::vector<std::string>& args, const std::vector<std::string>& resolved) {
  std::vector<const char*> av{cli.program().c_str()};
  for (const auto& a : args) av.push_back(a.c_str());
  apply_saved_defaults(cli, resolved);
  std::ostringstream ignored;
  cli.parse(int(av.size()), av.data(), ignored);
}

/// With --restart: what the restart's own command decides over the saved run's options (both
/// of the program's Options type, with members common and ck): the output folder (--out, else
/// the folder holding the checkpoint, the original OUT), threads, quiet, the checkpoint file,
/// and the checkpoint interval if --checkpoint-every was given (else `checkpoint_every` keeps
/// the saved one).
template <class Options>
void keep_restart_settings(const Cli& cli, const Options& given, Options& saved, long long& checkpoint_every) {
  saved.common.out = cli.was_set("--out") ? given.common.out : std::filesystem::path(given.ck.restart).parent_path().string();
  if (saved.common.out.empty()) saved.common.out = ".";
  saved.common.threads = given.common.threads;
  saved.common.quiet = given.common.quiet;
  if (cli.was_set("--checkpoint-every")) checkpoint_every = given.ck.every;
  saved.ck.restart = given.ck.restart;
}

}  // namespace bdem::app
