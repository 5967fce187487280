#pragma once
// Crash-safe output files: data go to a temporary file next to the target, which is
// renamed onto the final path only once everything has been written successfully.
// An exception or an interrupted run therefore never leaves a half-written result.

#include "bdem/core/error.hpp"

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <ostream>
#include <string>
#include <system_error>

#if defined(_WIN32)
#include <process.h>
#else
#include <unistd.h>
#endif

namespace bdem::io {

namespace detail {

inline long process_id() {
#if defined(_WIN32)
    return static_cast<long>(_getpid());
#else
    return static_cast<long>(::getpid());
#endif
}

/// Text of the current errno, or a fallback when the library left errno at 0.
inline std::string errno_text(int err, const char* fallback) {
    return err != 0 ? std::string(std::strerror(err)) : std::string(fallback);
}

inline std::filesystem::path parent_or_current(const std::filesystem::path& p) {
    auto parent = p.parent_path();
    return parent.empty() ? std::filesystem::path(".") : parent;
}

}  // namespace detail

/// A file that appears at its final path only after commit().
class AtomicFile {
public:
    /// Opens `path + ".tmp.<pid>.<counter>"` for binary writing. Throws bdem::Error
    /// naming the path if its folder does not exist or the file cannot be created.
    explicit AtomicFile(std::filesystem::path path) : path_(std::move(path)) {
        static std::atomic<unsigned long long> counter{0};
        temp_ = path_;
        temp_ += ".tmp." + std::to_string(detail::process_id()) + "." +
                 std::to_string(counter.fetch_add(1));

        const auto folder = detail::parent_or_current(path_);
        std::error_code ec;
        if (!std::filesystem::is_directory(folder, ec))
            throw Error("cannot write '" + path_.string() + "': folder '" + folder.string() +
                        "' does not exist" + (ec ? " (" + ec.message() + ")" : std::string()));
        errno = 0;
        out_.open(temp_, std::ios::binary | std::ios::trunc);
        if (!out_.is_open())
            throw Error("cannot write '" + path_.string() + "': " +
                        detail::errno_text(errno, "cannot create temporary file"));
    }

    AtomicFile(const AtomicFile&) = delete;
    AtomicFile& operator=(const AtomicFile&) = delete;

    /// Removes the temporary file unless commit() succeeded.
    ~AtomicFile() { discard(); }

    std::ostream& stream() { return out_; }
    const std::filesystem::path& path() const { return path_; }
    const std::filesystem::path& temp_path() const { return temp_; }
    bool committed() const { return committed_; }

    /// Flushes, checks for write errors, closes and renames onto the final path.
    void commit() {
        if (committed_) return;
        if (!out_.is_open()) throw Error("cannot write '" + path_.string() + "': file was discarded");
        errno = 0;
        out_.flush();
        const bool write_ok = out_.good();
        const int write_err = errno;
        out_.close();
        if (!write_ok || out_.fail()) {
            discard();
            throw Error("cannot write '" + path_.string() + "': " +
                        detail::errno_text(write_err, "write error"));
        }
        std::error_code ec;
        std::filesystem::rename(temp_, path_, ec);
        if (ec) {
            discard();
            throw Error("cannot write '" + path_.string() + "': rename failed: " + ec.message());
        }
        committed_ = true;
    }

    /// Closes and deletes the temporary file; the final path is left untouched.
    void discard() noexcept {
        if (committed_) return;
        if (out_.is_open()) out_.close();
        std::error_code ec;
        std::filesystem::remove(temp_, ec);
    }

private:
    std::filesystem::path path_;
    std::filesystem::path temp_;
    std::ofstream out_;
    bool committed_ = false;
};

/// Writes a whole file through `fill`; the target is replaced only if `fill` returns
/// normally and all data reach the disk.
inline void write_file_atomically(const std::filesystem::path& path,
                                  const std::function<void(std::ostream&)>& fill) {
    AtomicFile file(path);
    fill(file.stream());
    file.commit();
}

/// Creates `folder` (and its parents) and checks that files can be created in it.
/// Throws bdem::Error("output folder '...' cannot be written: <reason>") otherwise.
inline void ensure_output_directory(const std::filesystem::path& folder) {
    const auto fail = [&](const std::string& reason) {
        throw Error("output folder '" + folder.string() + "' cannot be written: " + reason);
    };
    std::error_code ec;
    std::filesystem::create_directories(folder, ec);
    if (ec) fail(ec.message());
    if (!std::filesystem::is_directory(folder, ec)) fail("not a directory");

    const auto probe =
        folder / (".bdem_write_probe." + std::to_string(detail::process_id()));
    errno = 0;
    {
        std::ofstream out(probe, std::ios::binary | std::ios::trunc);
        if (!out.is_open()) fail(detail::errno_text(errno, "cannot create files"));
        out << "probe";
        out.close();
        if (out.fail()) {
            std::filesystem::remove(probe, ec);
            fail(detail::errno_text(errno, "write error"));
        }
    }
    std::filesystem::remove(probe, ec);
    if (ec) fail("cannot remove probe file: " + ec.message());
}

}  // namespace bdem::io
