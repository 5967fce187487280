#pragma once
// CSV time-series/table writer. Numbers are written with 17 significant digits so
// that doubles read back bit for bit; the file appears only when complete.

#include "bdem/core/error.hpp"
#include "bdem/io/atomic_file.hpp"

#include <charconv>
#include <cstddef>
#include <exception>
#include <filesystem>
#include <initializer_list>
#include <iostream>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <vector>

namespace bdem::io {

namespace detail {

/// Appends `v` to `out`: integers exactly, floating point as "%.17g" (locale-free).
template <class T>
void append_csv_number(std::string& out, T v) {
    char buf[40];
    std::to_chars_result r;
    if constexpr (std::is_same_v<T, bool>)
        r = std::to_chars(buf, buf + sizeof buf, v ? 1 : 0);
    else if constexpr (std::is_floating_point_v<T>)
        r = std::to_chars(buf, buf + sizeof buf, static_cast<double>(v),
                          std::chars_format::general, 17);
    else
        r = std::to_chars(buf, buf + sizeof buf, v);
    out.append(buf, r.ptr);
}

/// Quotes a header cell if it contains a separator, quote or line break (RFC 4180).
inline std::string csv_cell(std::string_view s) {
    if (s.find_first_of(",\"\r\n") == std::string_view::npos) return std::string(s);
    std::string q = "\"";
    for (char c : s) {
        if (c == '"') q += '"';
        q += c;
    }
    return q + '"';
}

}  // namespace detail

/// Writes a header row, then numeric rows of exactly as many values as columns.
/// The data go to a temporary file that is renamed onto `path` by close(). If the
/// writer is destroyed without close(), it closes itself during normal scope exit but
/// discards the file while an exception is propagating.
class CsvWriter {
public:
    CsvWriter(std::filesystem::path path, std::vector<std::string> columns)
        : file_(std::make_unique<AtomicFile>(std::move(path))),
          columns_(std::move(columns)),
          uncaught_(std::uncaught_exceptions()) {
        if (columns_.empty())
            throw Error("CSV file '" + file_->path().string() + "': no columns given");
        std::string line;
        for (std::size_t i = 0; i < columns_.size(); ++i) {
            for (std::size_t j = 0; j < i; ++j)
                if (columns_[j] == columns_[i])
                    throw Error("CSV file '" + file_->path().string() + "': duplicate column '" +
                                columns_[i] + "'");
            if (i) line += ',';
            line += detail::csv_cell(columns_[i]);
        }
        line += '\n';
        file_->stream() << line;
    }

    CsvWriter(CsvWriter&&) noexcept = default;
    CsvWriter& operator=(CsvWriter&&) = delete;
    CsvWriter(const CsvWriter&) = delete;
    CsvWriter& operator=(const CsvWriter&) = delete;

    ~CsvWriter() {
        if (!file_ || file_->committed()) return;
        if (std::uncaught_exceptions() > uncaught_) {
            file_->discard();
            return;
        }
        try {
            close();
        } catch (const std::exception& e) {
            std::cerr << "bdem: " << e.what() << '\n';  // a destructor must not throw
        }
    }

    /// One row from individual numbers (any arithmetic types), e.g. row(t, 3, 0.5).
    template <class... Ts>
        requires(sizeof...(Ts) > 0 && (std::is_arithmetic_v<Ts> && ...))
    void row(Ts... values) {
        check_count(sizeof...(Ts));
        line_.clear();
        const auto put = [this](auto v) {
            if (!line_.empty()) line_ += ',';
            detail::append_csv_number(line_, v);
        };
        (put(values), ...);
        emit();
    }

    /// One row from a range of doubles.
    void row(std::span<const double> values) {
        check_count(values.size());
        line_.clear();
        for (std::size_t i = 0; i < values.size(); ++i) {
            if (i) line_ += ',';
            detail::append_csv_number(line_, values[i]);
        }
        emit();
    }
    void row(std::initializer_list<double> values) {
        row(std::span<const double>(values.begin(), values.size()));
    }

    /// Finishes the file and moves it onto its final path (idempotent).
    void close() {
        if (file_->committed()) return;
        file_->commit();
    }

    /// Abandons the file; nothing appears at the final path.
    void discard() { file_->discard(); }

    const std::filesystem::path& path() const { return file_->path(); }
    const std::vector<std::string>& columns() const { return columns_; }
    std::size_t rows() const { return rows_; }

private:
    void check_count(std::size_t n) const {
        if (file_->committed())
            throw Error("CSV file '" + path().string() + "': row written after close()");
        if (n != columns_.size())
            throw Error("CSV file '" + path().string() + "': row " + std::to_string(rows_ + 1) +
                        " has " + std::to_string(n) + " values but the header has " +
                        std::to_string(columns_.size()) + " columns");
    }
    void emit() {
        line_ += '\n';
        file_->stream() << line_;
        ++rows_;
    }

    std::unique_ptr<AtomicFile> file_;
    std::vector<std::string> columns_;
    int uncaught_;
    std::size_t rows_ = 0;
    std::string line_;
};

}  // namespace bdem::io
