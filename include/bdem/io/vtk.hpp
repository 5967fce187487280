#pragma once
// VTK XML output of particle snapshots (.vtu, UnstructuredGrid with one VTK_VERTEX
// cell per particle), of planar polygons with cell data (the walls of a scene,
// io/wall_vtk.hpp) and ParaView time-series collections (.pvd).
//
// Data arrays are written inline as format="binary": base64 of a UInt64 byte count
// followed by the raw values in native byte order, encoded as one stream (as VTK's
// own writer does). Positions and fields are Float64. In ParaView, use the
// "Point Gaussian" representation and scale by a radius field.

#include "bdem/core/error.hpp"
#include "bdem/io/atomic_file.hpp"

#include <Eigen/Core>

#include <bit>
#include <charconv>
#include <cmath>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <ostream>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace bdem::io {

namespace detail {

/// Streams bytes to `out` as base64 (RFC 4648 alphabet, '=' padding at the end).
class Base64Writer {
public:
    explicit Base64Writer(std::ostream& out) : out_(out) { text_.reserve(4096); }

    void write(const void* data, std::size_t n) {
        const auto* p = static_cast<const unsigned char*>(data);
        for (std::size_t i = 0; i < n; ++i) {
            triple_[fill_++] = p[i];
            if (fill_ == 3) emit(3);
        }
    }
    template <class T>
    void write_value(T v) { write(&v, sizeof v); }

    void finish() {
        if (fill_ > 0) emit(fill_);
        out_.write(text_.data(), static_cast<std::streamsize>(text_.size()));
        text_.clear();
    }

private:
    void emit(int n) {
        static constexpr char alphabet[] =
            "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
        const unsigned b0 = triple_[0], b1 = n > 1 ? triple_[1] : 0u, b2 = n > 2 ? triple_[2] : 0u;
        text_ += alphabet[b0 >> 2];
        text_ += alphabet[((b0 & 0x3u) << 4) | (b1 >> 4)];
        text_ += n > 1 ? alphabet[((b1 & 0xFu) << 2) | (b2 >> 6)] : '=';
        text_ += n > 2 ? alphabet[b2 & 0x3Fu] : '=';
        fill_ = 0;
        if (text_.size() >= 4000) {
            out_.write(text_.data(), static_cast<std::streamsize>(text_.size()));
            text_.clear();
        }
    }

    std::ostream& out_;
    std::string text_;
    unsigned char triple_[3] = {0, 0, 0};
    int fill_ = 0;
};

inline std::string xml_escape(std::string_view s) {
    std::string r;
    for (char c : s) {
        switch (c) {
            case '&': r += "&amp;"; break;
            case '<': r += "&lt;"; break;
            case '>': r += "&gt;"; break;
            case '"': r += "&quot;"; break;
            case '\'': r += "&apos;"; break;
            default: r += c;
        }
    }
    return r;
}

inline std::string vtk_number(double v) {
    char buf[40];
    auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 17);
    return std::string(buf, r.ptr);
}

constexpr const char* byte_order_name() {
    static_assert(std::endian::native == std::endian::little ||
                      std::endian::native == std::endian::big,
                  "mixed-endian platforms are not supported");
    return std::endian::native == std::endian::little ? "LittleEndian" : "BigEndian";
}

}  // namespace detail

/// One snapshot: point positions [m] plus named per-point fields, in insertion order.
/// All data are copied (as double), so the sources may change after the call.
class VtkPointData {
public:
    struct Field {
        std::string name;
        int components;              ///< 1 (scalar) or 3 (vector)
        std::vector<double> values;  ///< size() * components values, interleaved
    };

    explicit VtkPointData(std::span<const Eigen::Vector3d> positions) {
        xyz_.reserve(3 * positions.size());
        for (const auto& p : positions) xyz_.insert(xyz_.end(), {p.x(), p.y(), p.z()});
    }

    /// From positions of any scalar type (float, double, ...).
    template <class S, class A>
    static VtkPointData from(const std::vector<Eigen::Matrix<S, 3, 1>, A>& positions) {
        VtkPointData d(std::span<const Eigen::Vector3d>{});
        d.xyz_ = flatten(positions);
        return d;
    }

    void add_scalar(std::string name, std::span<const double> values) {
        check_new(name, values.size());
        fields_.push_back({std::move(name), 1, std::vector<double>(values.begin(), values.end())});
    }

    /// Any arithmetic element type (float, int, std::uint8_t, bool, ...) is converted.
    template <class T, class A>
        requires std::is_arithmetic_v<T>
    void add_scalar(std::string name, const std::vector<T, A>& values) {
        check_new(name, values.size());
        std::vector<double> v;
        v.reserve(values.size());
        for (auto x : values) v.push_back(static_cast<double>(x));
        fields_.push_back({std::move(name), 1, std::move(v)});
    }

    void add_vector(std::string name, std::span<const Eigen::Vector3d> values) {
        check_new(name, values.size());
        std::vector<double> v;
        v.reserve(3 * values.size());
        for (const auto& p : values) v.insert(v.end(), {p.x(), p.y(), p.z()});
        fields_.push_back({std::move(name), 3, std::move(v)});
    }

    template <class S, class A>
    void add_vector(std::string name, const std::vector<Eigen::Matrix<S, 3, 1>, A>& values) {
        check_new(name, values.size());
        fields_.push_back({std::move(name), 3, flatten(values)});
    }

    std::size_t size() const { return xyz_.size() / 3; }
    const std::vector<double>& positions_xyz() const { return xyz_; }
    const std::vector<Field>& fields() const { return fields_; }

    /// True if no position or field value is NaN or infinite (such values are still
    /// written as they are; ParaView shows them but filters may misbehave).
    bool all_finite() const {
        const auto finite = [](const std::vector<double>& v) {
            for (double x : v)
                if (!std::isfinite(x)) return false;
            return true;
        };
        if (!finite(xyz_)) return false;
        for (const auto& f : fields_)
            if (!finite(f.values)) return false;
        return true;
    }

private:
    template <class S, class A>
    static std::vector<double> flatten(const std::vector<Eigen::Matrix<S, 3, 1>, A>& v) {
        std::vector<double> out;
        out.reserve(3 * v.size());
        for (const auto& p : v)
            out.insert(out.end(), {static_cast<double>(p.x()), static_cast<double>(p.y()),
                                   static_cast<double>(p.z())});
        return out;
    }

    void check_new(const std::string& name, std::size_t n) const {
        if (name.empty()) throw Error("VTK field name must not be empty");
        if (n != size())
            throw Error("VTK field '" + name + "' has " + std::to_string(n) +
                        " values but there are " + std::to_string(size()) + " points");
        for (const auto& f : fields_)
            if (f.name == name) throw Error("VTK field '" + name + "' added twice");
    }

    std::vector<double> xyz_;
    std::vector<Field> fields_;
};

namespace detail {

inline void vtu_array_open(std::ostream& os, const char* type, std::string_view name,
                           int components) {
    os << "        <DataArray type=\"" << type << "\" Name=\"" << xml_escape(name) << '"';
    if (components > 0) os << " NumberOfComponents=\"" << components << '"';
    os << " format=\"binary\">\n          ";
}
inline void vtu_array_close(std::ostream& os) { os << "\n        </DataArray>\n"; }

inline void vtu_float64_array(std::ostream& os, std::string_view name, int components,
                              const std::vector<double>& values) {
    vtu_array_open(os, "Float64", name, components);
    Base64Writer b64(os);
    b64.write_value(static_cast<std::uint64_t>(values.size() * sizeof(double)));
    b64.write(values.data(), values.size() * sizeof(double));
    b64.finish();
    vtu_array_close(os);
}

/// Writes the .vtu document for `data` to `os`.
inline void write_vtu(std::ostream& os, const VtkPointData& data) {
    const std::size_t n = data.size();
    os << "<?xml version=\"1.0\"?>\n"
       << "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\""
       << byte_order_name() << "\" header_type=\"UInt64\">\n"
       << "  <UnstructuredGrid>\n"
       << "    <Piece NumberOfPoints=\"" << n << "\" NumberOfCells=\"" << n << "\">\n"
       << "      <PointData>\n";
    for (const auto& f : data.fields()) vtu_float64_array(os, f.name, f.components, f.values);
    os << "      </PointData>\n      <Points>\n";
    vtu_float64_array(os, "Points", 3, data.positions_xyz());
    os << "      </Points>\n      <Cells>\n";

    // One VTK_VERTEX (type 1) per point: connectivity i, offsets i + 1.
    for (std::int64_t shift : {0, 1}) {
        vtu_array_open(os, "Int64", shift == 0 ? "connectivity" : "offsets", 0);
        Base64Writer b64(os);
        b64.write_value(static_cast<std::uint64_t>(n * sizeof(std::int64_t)));
        for (std::size_t i = 0; i < n; ++i) b64.write_value(static_cast<std::int64_t>(i) + shift);
        b64.finish();
        vtu_array_close(os);
    }
    vtu_array_open(os, "UInt8", "types", 0);
    Base64Writer b64(os);
    b64.write_value(static_cast<std::uint64_t>(n));
    for (std::size_t i = 0; i < n; ++i) b64.write_value(std::uint8_t{1});
    b64.finish();
    vtu_array_close(os);
    os << "      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n";
}

}  // namespace detail

/// Planar polygons (m) with per-polygon fields, in insertion order: surfaces such as the walls
/// of a scene (io/wall_vtk.hpp). Written as VTK_POLYGON cells (type 7); the vertices of a
/// polygon are listed counter-clockwise about the normal it is drawn with.
class VtkPolygonData {
public:
    struct Field {
        std::string name;
        int components;              ///< 1 (scalar) or 3 (vector)
        std::vector<double> values;  ///< size() * components values, interleaved
    };

    /// Appends a polygon of at least three finite vertices (m). Fields must be added after the
    /// last polygon, one value (or vector) per polygon.
    void add_polygon(std::span<const Eigen::Vector3d> vertices) {
        if (vertices.size() < 3)
            throw Error("VTK polygon: needs at least 3 vertices, got " + std::to_string(vertices.size()));
        if (!fields_.empty()) throw Error("VTK polygon: add every polygon before the fields");
        for (const auto& v : vertices) {
            if (!v.allFinite()) throw Error("VTK polygon: vertices must be finite");
            xyz_.insert(xyz_.end(), {v.x(), v.y(), v.z()});
        }
        offsets_.push_back(static_cast<std::int64_t>(xyz_.size() / 3));
    }
    void add_scalar(std::string name, std::span<const double> values) {
        check_new(name, values.size());
        fields_.push_back({std::move(name), 1, std::vector<double>(values.begin(), values.end())});
    }
    void add_vector(std::string name, std::span<const Eigen::Vector3d> values) {
        check_new(name, values.size());
        Field f{std::move(name), 3, {}};
        for (const auto& v : values) f.values.insert(f.values.end(), {v.x(), v.y(), v.z()});
        fields_.push_back(std::move(f));
    }

    std::size_t size() const { return offsets_.size(); }  ///< polygons
    std::size_t points() const { return xyz_.size() / 3; }
    const std::vector<double>& positions_xyz() const { return xyz_; }
    const std::vector<std::int64_t>& offsets() const { return offsets_; }  ///< end of each polygon's vertices
    const std::vector<Field>& fields() const { return fields_; }

private:
    void check_new(const std::string& name, std::size_t n) const {
        if (n != size())
            throw Error("VTK polygon field '" + name + "' has " + std::to_string(n) + " values for " +
                        std::to_string(size()) + " polygons");
        for (const auto& f : fields_)
            if (f.name == name) throw Error("VTK polygon field '" + name + "' added twice");
    }

    std::vector<double> xyz_;
    std::vector<std::int64_t> offsets_;
    std::vector<Field> fields_;
};

namespace detail {

/// Writes the .vtu document for the polygons of `data` to `os` (cell data: the fields).
inline void write_vtu(std::ostream& os, const VtkPolygonData& data) {
    os << "<?xml version=\"1.0\"?>\n"
       << "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\""
       << byte_order_name() << "\" header_type=\"UInt64\">\n"
       << "  <UnstructuredGrid>\n"
       << "    <Piece NumberOfPoints=\"" << data.points() << "\" NumberOfCells=\"" << data.size() << "\">\n"
       << "      <CellData>\n";
    for (const auto& f : data.fields()) vtu_float64_array(os, f.name, f.components, f.values);
    os << "      </CellData>\n      <Points>\n";
    vtu_float64_array(os, "Points", 3, data.positions_xyz());
    os << "      </Points>\n      <Cells>\n";
    {
        vtu_array_open(os, "Int64", "connectivity", 0);
        Base64Writer b64(os);
        b64.write_value(static_cast<std::uint64_t>(data.points() * sizeof(std::int64_t)));
        for (std::size_t i = 0; i < data.points(); ++i) b64.write_value(static_cast<std::int64_t>(i));
        b64.finish();
        vtu_array_close(os);
    }
    {
        vtu_array_open(os, "Int64", "offsets", 0);
        Base64Writer b64(os);
        b64.write_value(static_cast<std::uint64_t>(data.size() * sizeof(std::int64_t)));
        for (std::int64_t o : data.offsets()) b64.write_value(o);
        b64.finish();
        vtu_array_close(os);
    }
    vtu_array_open(os, "UInt8", "types", 0);
    Base64Writer b64(os);
    b64.write_value(static_cast<std::uint64_t>(data.size()));
    for (std::size_t i = 0; i < data.size(); ++i) b64.write_value(std::uint8_t{7});  // VTK_POLYGON
    b64.finish();
    vtu_array_close(os);
    os << "      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n";
}

}  // namespace detail

/// Writes one snapshot as a .vtu file (atomically: the file appears only when complete).
inline void write_vtu(const std::filesystem::path& file, const VtkPointData& data) {
    write_file_atomically(file, [&](std::ostream& os) { detail::write_vtu(os, data); });
}

/// Writes polygons as a .vtu file (atomically).
inline void write_vtu(const std::filesystem::path& file, const VtkPolygonData& data) {
    write_file_atomically(file, [&](std::ostream& os) { detail::write_vtu(os, data); });
}

/// A ParaView time series: DIR/basename_000000.vtu, DIR/basename_000001.vtu, ... and
/// DIR/basename.pvd listing them with their times. The folder is created if needed.
/// A new series with the same folder and basename overwrites an earlier one.
class VtkSeries {
public:
    struct Snapshot {
        double time_s;
        std::filesystem::path file;  ///< full path of the .vtu file
    };

    VtkSeries(std::filesystem::path directory, std::string basename)
        : dir_(std::move(directory)), base_(std::move(basename)) {
        if (base_.empty() || base_.find_first_of("/\\") != std::string::npos)
            throw Error("VTK series basename '" + base_ + "' must be a non-empty file name");
        ensure_output_directory(dir_);
    }

    /// Writes the next snapshot, then rewrites the .pvd listing all snapshots so far.
    /// Returns the path of the new .vtu file.
    template <class Data>
        requires std::same_as<Data, VtkPointData> || std::same_as<Data, VtkPolygonData>
    std::filesystem::path write(double time_s, const Data& data) {
        if (!std::isfinite(time_s))
            throw Error("VTK series '" + base_ + "': snapshot time must be finite");
        std::string index = std::to_string(snapshots_.size());
        if (index.size() < 6) index.insert(0, 6 - index.size(), '0');
        const auto file = dir_ / (base_ + "_" + index + ".vtu");
        write_vtu(file, data);
        snapshots_.push_back({time_s, file});
        write_file_atomically(pvd_path(), [&](std::ostream& os) {
            os << "<?xml version=\"1.0\"?>\n"
               << "<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\""
               << detail::byte_order_name() << "\">\n  <Collection>\n";
            for (const auto& s : snapshots_)
                os << "    <DataSet timestep=\"" << detail::vtk_number(s.time_s)
                   << "\" group=\"\" part=\"0\" file=\""
                   << detail::xml_escape(s.file.filename().string()) << "\"/>\n";
            os << "  </Collection>\n</VTKFile>\n";
        });
        return file;
    }

    /// Continues a series written earlier (e.g. by the run a checkpoint restarts): snapshots
    /// 0 .. times.size()-1 are taken as already on disk with these times (s), so the next
    /// write() appends snapshot times.size() and lists them all in the .pvd. Writes nothing.
    void resume(const std::vector<double>& times) {
        snapshots_.clear();
        for (std::size_t k = 0; k < times.size(); ++k) {
            std::string index = std::to_string(k);
            if (index.size() < 6) index.insert(0, 6 - index.size(), '0');
            snapshots_.push_back({times[k], dir_ / (base_ + "_" + index + ".vtu")});
        }
    }

    std::filesystem::path pvd_path() const { return dir_ / (base_ + ".pvd"); }
    const std::vector<Snapshot>& snapshots() const { return snapshots_; }

private:
    std::filesystem::path dir_;
    std::string base_;
    std::vector<Snapshot> snapshots_;
};

}  // namespace bdem::io
