// bdem-test-group: solids
// Tests of the output helpers (atomic files, CSV, VTK, JSON), the command-line parser
// and the error helpers.

#include "bdem/app/cli.hpp"
#include "bdem/core/error.hpp"
#include "bdem/io/atomic_file.hpp"
#include "bdem/io/csv.hpp"
#include "bdem/io/json.hpp"
#include "bdem/io/vtk.hpp"
#include "bdem/io/wall_vtk.hpp"
#include "bdem/data/system.hpp"
#include "bdem/wall/plane_walls.hpp"

#include <catch2/catch.hpp>

#include <algorithm>

#include <Eigen/Core>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <unistd.h>

namespace fs = std::filesystem;
using Catch::Matchers::Contains;

namespace {

/// A fresh folder under the system temp folder, removed at the end of the test.
struct TempDir {
    fs::path path;
    TempDir() {
        static int counter = 0;
        path = fs::temp_directory_path() /
               ("bdem_test_io_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
        fs::remove_all(path);
        fs::create_directories(path);
    }
    ~TempDir() {
        std::error_code ec;
        fs::remove_all(path, ec);
    }
    fs::path operator/(const std::string& name) const { return path / name; }
};

std::string read_text(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    REQUIRE(in.good());
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::vector<std::string> split(const std::string& s, char sep) {
    std::vector<std::string> parts;
    std::string cur;
    for (char c : s) {
        if (c == sep) {
            parts.push_back(cur);
            cur.clear();
        } else {
            cur += c;
        }
    }
    parts.push_back(cur);
    return parts;
}

std::vector<std::string> lines_of(const fs::path& p) {
    std::ifstream in(p);
    std::vector<std::string> lines;
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    return lines;
}

/// Names of the files in `dir`.
std::vector<std::string> listing(const fs::path& dir) {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
    return names;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// ---- minimal VTK XML reader for the round-trip tests ------------------------------

std::vector<unsigned char> base64_decode(const std::string& text) {
    auto value = [](char c) -> int {
        if (c >= 'A' && c <= 'Z') return c - 'A';
        if (c >= 'a' && c <= 'z') return c - 'a' + 26;
        if (c >= '0' && c <= '9') return c - '0' + 52;
        if (c == '+') return 62;
        if (c == '/') return 63;
        return -1;
    };
    std::string clean;
    for (char c : text)
        if (value(c) >= 0 || c == '=') clean += c;
    REQUIRE(clean.size() % 4 == 0);
    std::vector<unsigned char> out;
    for (std::size_t i = 0; i < clean.size(); i += 4) {  // each group may carry padding
        int v[4];
        int pad = 0;
        for (int k = 0; k < 4; ++k) {
            v[k] = clean[i + k] == '=' ? (++pad, 0) : value(clean[i + k]);
        }
        const unsigned triple = (unsigned(v[0]) << 18) | (unsigned(v[1]) << 12) |
                                (unsigned(v[2]) << 6) | unsigned(v[3]);
        out.push_back(static_cast<unsigned char>(triple >> 16));
        if (pad < 2) out.push_back(static_cast<unsigned char>(triple >> 8));
        if (pad < 1) out.push_back(static_cast<unsigned char>(triple));
    }
    return out;
}

std::map<std::string, std::string> attributes(const std::string& tag) {
    std::map<std::string, std::string> attrs;
    std::size_t pos = 0;
    while ((pos = tag.find("=\"", pos)) != std::string::npos) {
        std::size_t name_start = tag.rfind(' ', pos) + 1;
        const std::size_t value_end = tag.find('"', pos + 2);
        attrs[tag.substr(name_start, pos - name_start)] = tag.substr(pos + 2, value_end - pos - 2);
        pos = value_end + 1;
    }
    return attrs;
}

struct VtkArray {
    std::map<std::string, std::string> attrs;
    std::vector<unsigned char> bytes;  // payload after the UInt64 byte-count header

    template <class T>
    std::vector<T> as() const {
        REQUIRE(bytes.size() % sizeof(T) == 0);
        std::vector<T> v(bytes.size() / sizeof(T));
        std::memcpy(v.data(), bytes.data(), bytes.size());
        return v;
    }
};

struct ParsedVtu {
    std::map<std::string, std::string> file_attrs;
    std::map<std::string, std::string> piece_attrs;
    std::vector<std::string> names;  // all DataArray names in file order
    std::map<std::string, VtkArray> arrays;
};

std::string opening_tag(const std::string& xml, const std::string& element) {
    const auto start = xml.find("<" + element + " ");
    REQUIRE(start != std::string::npos);
    return xml.substr(start, xml.find('>', start) - start);
}

ParsedVtu parse_vtu(const std::string& xml) {
    ParsedVtu r;
    r.file_attrs = attributes(opening_tag(xml, "VTKFile"));
    r.piece_attrs = attributes(opening_tag(xml, "Piece"));
    std::size_t pos = 0;
    while ((pos = xml.find("<DataArray ", pos)) != std::string::npos) {
        const std::size_t tag_end = xml.find('>', pos);
        const std::size_t close = xml.find("</DataArray>", tag_end);
        REQUIRE(close != std::string::npos);
        VtkArray a;
        a.attrs = attributes(xml.substr(pos, tag_end - pos));
        REQUIRE(a.attrs["format"] == "binary");
        const auto raw = base64_decode(xml.substr(tag_end + 1, close - tag_end - 1));
        REQUIRE(raw.size() >= 8);
        std::uint64_t count = 0;
        std::memcpy(&count, raw.data(), 8);
        REQUIRE(count == raw.size() - 8);
        a.bytes.assign(raw.begin() + 8, raw.end());
        const std::string name = a.attrs["Name"];
        r.names.push_back(name);
        r.arrays[name] = std::move(a);
        pos = close;
    }
    return r;
}

// ---- CLI helper --------------------------------------------------------------------

struct Args {
    std::vector<std::string> storage;
    std::vector<const char*> ptrs;
    Args(std::initializer_list<std::string> args) : storage(args) {
        ptrs.push_back("prog");
        for (const auto& s : storage) ptrs.push_back(s.c_str());
    }
    int argc() const { return static_cast<int>(ptrs.size()); }
    const char* const* argv() const { return ptrs.data(); }
};

/// The message of the CliError thrown by parsing `args`, or "" if none.
std::string cli_error(bdem::app::Cli& cli, std::initializer_list<std::string> args) {
    Args a(args);
    std::ostringstream help;
    try {
        cli.parse(a.argc(), a.argv(), help);
    } catch (const bdem::app::CliError& e) {
        return e.what();
    }
    return "";
}

}  // namespace

// ---- error helpers -----------------------------------------------------------------

TEST_CASE("Invalid parameters are reported with name, value, unit and valid range") {
    try {
        bdem::throw_invalid("radius", -0.001, "> 0", "m");
        FAIL("no exception");
    } catch (const bdem::InvalidParameter& e) {
        CHECK(std::string(e.what()) == "invalid parameter 'radius' = -0.001 m: must be > 0");
    }
    CHECK(bdem::require_positive("radius", 0.01, "m") == 0.01);
    CHECK_THROWS_AS(bdem::require_positive("radius", 0.0, "m"), bdem::InvalidParameter);
    CHECK_THROWS_AS(bdem::require_positive("count", -3), bdem::InvalidParameter);
    CHECK_THROWS_AS(bdem::require_positive("radius", std::nan(""), "m"), bdem::Error);

    CHECK(bdem::require_range("restitution", 0.5, 0, 1) == 0.5);
    CHECK(bdem::require_range("restitution", 1.0, 0, 1) == 1.0);
    CHECK_THROWS_WITH(bdem::require_range("restitution", 1.0, 0, 1, true, false),
                      "invalid parameter 'restitution' = 1: must be in [0, 1)");
    CHECK_THROWS_WITH(bdem::require_range("poisson_ratio", 0.5, -1.0, 0.5, false, false),
                      Contains("must be in (-1, 0.5)"));
    CHECK_THROWS_WITH(bdem::require_range("gap", 2.0, 0.0, 1.0, true, true, "m"),
                      "invalid parameter 'gap' = 2 m: must be in [0, 1]");
}

// ---- atomic files ------------------------------------------------------------------

TEST_CASE("An atomic file appears at its final path only when committed") {
    TempDir dir;
    const auto target = dir / "result.txt";
    {
        bdem::io::AtomicFile f(target);
        f.stream() << "hello";
        CHECK_FALSE(fs::exists(target));
        CHECK(fs::exists(f.temp_path()));
        f.commit();
        CHECK(f.committed());
    }
    CHECK(read_text(target) == "hello");
    CHECK(listing(dir.path) == std::vector<std::string>{"result.txt"});

    // Replacing: the old content stays until the new one is committed.
    bdem::io::AtomicFile g(target);
    g.stream() << "new";
    CHECK(read_text(target) == "hello");
    g.commit();
    CHECK(read_text(target) == "new");
}

TEST_CASE("An atomic file destroyed without commit leaves neither a final nor a temp file") {
    TempDir dir;
    const auto target = dir / "never.txt";
    {
        bdem::io::AtomicFile f(target);
        f.stream() << "partial data";
    }
    CHECK_FALSE(fs::exists(target));
    CHECK(listing(dir.path).empty());

    // An exception inside write_file_atomically keeps the previous file intact.
    bdem::io::write_file_atomically(target, [](std::ostream& os) { os << "v1"; });
    CHECK_THROWS_AS(bdem::io::write_file_atomically(target,
                                                    [](std::ostream& os) {
                                                        os << "v2 half";
                                                        throw std::runtime_error("interrupted");
                                                    }),
                    std::runtime_error);
    CHECK(read_text(target) == "v1");
    CHECK(listing(dir.path) == std::vector<std::string>{"never.txt"});
}

TEST_CASE("Writing into a folder that cannot exist throws an error naming the folder") {
    TempDir dir;
    const auto blocker = dir / "somefile";
    std::ofstream(blocker) << "a regular file, not a folder";
    const auto bad_folder = blocker / "sub";

    CHECK_THROWS_WITH(bdem::io::AtomicFile(bad_folder / "x.csv"), Contains(bad_folder.string()));
    CHECK_THROWS_AS(bdem::io::AtomicFile(bad_folder / "x.csv"), bdem::Error);
    CHECK_THROWS_WITH(bdem::io::AtomicFile(dir / "missing" / "x.csv"),
                      Contains((dir / "missing").string()) && Contains("does not exist"));
    CHECK_THROWS_WITH(bdem::io::ensure_output_directory(bad_folder),
                      Contains("output folder '" + bad_folder.string() + "' cannot be written: "));
    CHECK_THROWS_WITH(bdem::io::CsvWriter(bad_folder / "t.csv", {"a"}),
                      Contains(bad_folder.string()));
    CHECK_THROWS_WITH(bdem::io::VtkSeries(bad_folder, "p"), Contains(bad_folder.string()));
    bdem::io::JsonSummary j;
    j.set("a", 1);
    CHECK_THROWS_WITH(j.write(bad_folder / "s.json"), Contains(bad_folder.string()));
}

TEST_CASE("ensure_output_directory creates nested folders and accepts existing ones") {
    TempDir dir;
    const auto nested = dir / "a" / "b" / "c";
    bdem::io::ensure_output_directory(nested);
    CHECK(fs::is_directory(nested));
    bdem::io::ensure_output_directory(nested);
    CHECK(listing(nested).empty());  // the probe file is removed
}

// ---- CSV ---------------------------------------------------------------------------

TEST_CASE("CSV files have a header row and rows whose doubles read back bit for bit") {
    TempDir dir;
    const auto path = dir / "series.csv";
    const std::vector<double> awkward = {0.1,
                                         1.0 / 3.0,
                                         -2.5e-300,
                                         6.02214076e23,
                                         std::numeric_limits<double>::denorm_min(),
                                         std::numeric_limits<double>::max(),
                                         -0.0,
                                         9.80665};
    {
        bdem::io::CsvWriter csv(path, {"time_s", "step", "value"});
        for (std::size_t i = 0; i < awkward.size(); ++i)
            csv.row(awkward[i] * 0.5, static_cast<long long>(i), awkward[i]);
        const std::vector<double> v = {1.5, 2.0, 3.25};
        csv.row(v);
        csv.row({4.0, 5.0, 6.0});
        CHECK(csv.rows() == awkward.size() + 2);
        CHECK_FALSE(fs::exists(path));
        csv.close();
    }
    const auto lines = lines_of(path);
    REQUIRE(lines.size() == awkward.size() + 3);
    CHECK(lines[0] == "time_s,step,value");
    for (std::size_t i = 0; i < awkward.size(); ++i) {
        const auto cells = split(lines[i + 1], ',');
        REQUIRE(cells.size() == 3);
        CHECK(same_bits(std::stod(cells[0]), awkward[i] * 0.5));
        CHECK(cells[1] == std::to_string(i));
        CHECK(same_bits(std::strtod(cells[2].c_str(), nullptr), awkward[i]));
    }
    CHECK(lines[awkward.size() + 1] == "1.5,2,3.25");
    CHECK(lines[awkward.size() + 2] == "4,5,6");
}

TEST_CASE("CSV rows with the wrong number of values are rejected") {
    TempDir dir;
    bdem::io::CsvWriter csv(dir / "t.csv", {"a", "b"});
    CHECK_THROWS_WITH(csv.row(1.0), Contains("1 values") && Contains("2 columns"));
    CHECK_THROWS_AS(csv.row(1.0, 2.0, 3.0), bdem::Error);
    const std::vector<double> three = {1, 2, 3};
    CHECK_THROWS_AS(csv.row(three), bdem::Error);
    csv.row(1, 2);
    CHECK(csv.rows() == 1);
    CHECK_THROWS_AS(bdem::io::CsvWriter(dir / "u.csv", {"a", "a"}), bdem::Error);
    CHECK_THROWS_AS(bdem::io::CsvWriter(dir / "v.csv", {}), bdem::Error);
}

TEST_CASE("A CSV writer closes itself at scope exit but discards its file during an exception") {
    TempDir dir;
    {
        bdem::io::CsvWriter csv(dir / "kept.csv", {"x"});
        csv.row(1.0);
    }
    CHECK(lines_of(dir / "kept.csv") == std::vector<std::string>{"x", "1"});

    try {
        bdem::io::CsvWriter csv(dir / "dropped.csv", {"x"});
        csv.row(1.0);
        throw std::runtime_error("simulation diverged");
    } catch (const std::runtime_error&) {
    }
    CHECK_FALSE(fs::exists(dir / "dropped.csv"));
    CHECK(listing(dir.path) == std::vector<std::string>{"kept.csv"});
}

TEST_CASE("CSV header cells containing commas or quotes are quoted") {
    TempDir dir;
    {
        bdem::io::CsvWriter csv(dir / "q.csv", {"force, N", "say \"hi\""});
        csv.row(1, 2);
    }
    CHECK(lines_of(dir / "q.csv")[0] == "\"force, N\",\"say \"\"hi\"\"\"");
}

// ---- VTK ---------------------------------------------------------------------------

TEST_CASE("A VTU file round-trips positions, a scalar field and a vector field") {
    TempDir dir;
    std::vector<Eigen::Vector3d> pos;
    std::vector<double> radius;
    std::vector<Eigen::Vector3d> vel;
    std::vector<int> ids;
    for (int i = 0; i < 7; ++i) {  // 7 points: exercises base64 padding
        pos.emplace_back(0.1 * i, -1.0 / (i + 1), 1e-7 * i * i);
        radius.push_back(0.02 + 0.001 * i);
        vel.emplace_back(i, 2.0 * i, -0.5 * i);
        ids.push_back(100 + i);
    }
    bdem::io::VtkPointData data(pos);
    data.add_scalar("radius", radius);
    data.add_vector("velocity", vel);
    data.add_scalar("id", ids);
    CHECK(data.size() == 7);
    CHECK(data.all_finite());

    const auto file = dir / "snap.vtu";
    bdem::io::write_vtu(file, data);
    const std::string xml = read_text(file);
    CHECK(xml.rfind("<?xml version=\"1.0\"?>", 0) == 0);
    const auto vtu = parse_vtu(xml);

    CHECK(vtu.file_attrs.at("type") == "UnstructuredGrid");
    CHECK(vtu.file_attrs.at("header_type") == "UInt64");
    CHECK(vtu.file_attrs.at("byte_order") == "LittleEndian");
    CHECK(vtu.piece_attrs.at("NumberOfPoints") == "7");
    CHECK(vtu.piece_attrs.at("NumberOfCells") == "7");
    CHECK(vtu.names == std::vector<std::string>{"radius", "velocity", "id", "Points",
                                                "connectivity", "offsets", "types"});

    const auto& points = vtu.arrays.at("Points");
    CHECK(points.attrs.at("type") == "Float64");
    CHECK(points.attrs.at("NumberOfComponents") == "3");
    const auto xyz = points.as<double>();
    REQUIRE(xyz.size() == 21);
    for (int i = 0; i < 7; ++i)
        for (int k = 0; k < 3; ++k) CHECK(same_bits(xyz[3 * i + k], pos[i][k]));

    const auto r = vtu.arrays.at("radius").as<double>();
    CHECK(vtu.arrays.at("radius").attrs.at("NumberOfComponents") == "1");
    REQUIRE(r.size() == 7);
    for (int i = 0; i < 7; ++i) CHECK(same_bits(r[i], radius[i]));

    const auto v = vtu.arrays.at("velocity").as<double>();
    REQUIRE(v.size() == 21);
    for (int i = 0; i < 7; ++i)
        for (int k = 0; k < 3; ++k) CHECK(v[3 * i + k] == vel[i][k]);

    const auto id = vtu.arrays.at("id").as<double>();
    REQUIRE(id.size() == 7);
    CHECK(id[6] == 106.0);

    const auto conn = vtu.arrays.at("connectivity").as<std::int64_t>();
    const auto offs = vtu.arrays.at("offsets").as<std::int64_t>();
    const auto types = vtu.arrays.at("types").as<std::uint8_t>();
    CHECK(vtu.arrays.at("connectivity").attrs.at("type") == "Int64");
    CHECK(vtu.arrays.at("types").attrs.at("type") == "UInt8");
    REQUIRE(conn.size() == 7);
    REQUIRE(offs.size() == 7);
    REQUIRE(types.size() == 7);
    for (int i = 0; i < 7; ++i) {
        CHECK(conn[i] == i);
        CHECK(offs[i] == i + 1);
        CHECK(types[i] == 1);  // VTK_VERTEX
    }
}

TEST_CASE("VTK snapshots accept float positions and an empty point set") {
    TempDir dir;
    std::vector<Eigen::Vector3f> posf = {{1.5f, 2.5f, 3.5f}, {0.25f, 0.0f, -1.0f}};
    auto data = bdem::io::VtkPointData::from(posf);
    data.add_vector("force", std::vector<Eigen::Vector3f>{{1, 0, 0}, {0, 1, 0}});
    data.add_scalar("broken", std::vector<std::uint8_t>{0, 1});
    bdem::io::write_vtu(dir / "f.vtu", data);
    const auto vtu = parse_vtu(read_text(dir / "f.vtu"));
    CHECK(vtu.arrays.at("Points").as<double>() ==
          std::vector<double>{1.5, 2.5, 3.5, 0.25, 0.0, -1.0});
    CHECK(vtu.arrays.at("broken").as<double>() == std::vector<double>{0.0, 1.0});

    bdem::io::VtkPointData empty(std::span<const Eigen::Vector3d>{});
    empty.add_scalar("radius", std::vector<double>{});
    bdem::io::write_vtu(dir / "empty.vtu", empty);
    const auto e = parse_vtu(read_text(dir / "empty.vtu"));
    CHECK(e.piece_attrs.at("NumberOfPoints") == "0");
    CHECK(e.arrays.at("Points").bytes.empty());
}

TEST_CASE("VTK fields of the wrong size are rejected naming the field and both sizes") {
    std::vector<Eigen::Vector3d> pos(4, Eigen::Vector3d::Zero());
    bdem::io::VtkPointData data(pos);
    CHECK_THROWS_WITH(data.add_scalar("radius", std::vector<double>(3, 1.0)),
                      Contains("'radius'") && Contains("3 values") && Contains("4 points"));
    CHECK_THROWS_WITH(data.add_vector("velocity", std::vector<Eigen::Vector3d>(5)),
                      Contains("'velocity'") && Contains("5") && Contains("4"));
    data.add_scalar("radius", std::vector<double>(4, 1.0));
    CHECK_THROWS_AS(data.add_scalar("radius", std::vector<double>(4, 1.0)), bdem::Error);
    CHECK(data.all_finite());
    data.add_scalar("bad", std::vector<double>{0, 0, std::nan(""), 0});
    CHECK_FALSE(data.all_finite());
}

TEST_CASE("A PVD collection lists every snapshot with its time") {
    TempDir dir;
    const auto out = dir / "vtk";  // created by the series
    bdem::io::VtkSeries series(out, "ballast");
    std::vector<Eigen::Vector3d> pos = {{0, 0, 0}, {1, 1, 1}};
    const std::vector<double> times = {0.0, 1e-4, 2.5e-4};
    for (double t : times) {
        bdem::io::VtkPointData data(pos);
        data.add_scalar("t", std::vector<double>(2, t));
        const auto file = series.write(t, data);
        CHECK(fs::exists(file));
    }
    CHECK(fs::exists(out / "ballast_000000.vtu"));
    CHECK(fs::exists(out / "ballast_000002.vtu"));
    CHECK(series.snapshots().size() == 3);
    CHECK(series.pvd_path() == out / "ballast.pvd");

    const std::string pvd = read_text(out / "ballast.pvd");
    CHECK(attributes(opening_tag(pvd, "VTKFile")).at("type") == "Collection");
    std::vector<std::pair<double, std::string>> listed;
    std::size_t pos_in = 0;
    while ((pos_in = pvd.find("<DataSet ", pos_in)) != std::string::npos) {
        const auto end = pvd.find("/>", pos_in);
        auto a = attributes(pvd.substr(pos_in, end - pos_in));
        listed.emplace_back(std::stod(a.at("timestep")), a.at("file"));
        pos_in = end;
    }
    REQUIRE(listed.size() == 3);
    for (std::size_t i = 0; i < 3; ++i) {
        CHECK(same_bits(listed[i].first, times[i]));
        CHECK(fs::exists(out / listed[i].second));
    }
    CHECK(listed[1].second == "ballast_000001.vtu");
    for (const auto& name : listing(out)) CHECK(name.find(".tmp.") == std::string::npos);
}

// ---- walls as polygons ------------------------------------------------------------

namespace {
/// Vector area of a planar polygon (m^2): its length is the area, its direction the normal
/// about which the vertices run counter-clockwise.
Eigen::Vector3d vector_area(const std::vector<Eigen::Vector3d>& p) {
    Eigen::Vector3d a = Eigen::Vector3d::Zero();
    for (std::size_t k = 0; k < p.size(); ++k) a += 0.5 * p[k].cross(p[(k + 1) % p.size()]);
    return a;
}
}  // namespace

TEST_CASE("A plane cut by a box gives the known polygon, counter-clockwise about the normal") {
    using V = Eigen::Vector3d;
    SECTION("a level plane in a box of 1 x 2 x 1 m: the 2 m^2 rectangle at its height") {
        const auto p = bdem::io::plane_in_box(V(5, 5, 0.3), V(0, 0, 2), V(0, 0, 0), V(1, 2, 1));
        REQUIRE(p.size() == 4);
        for (const auto& x : p) CHECK(x.z() == Approx(0.3).margin(1e-12));
        const V a = vector_area(p);
        CHECK(a.z() == Approx(2.0).epsilon(1e-12));
        CHECK(a.head<2>().norm() == Approx(0).margin(1e-12));
        // the downward normal (a lid) runs the other way round
        CHECK(vector_area(bdem::io::plane_in_box(V(0, 0, 0.3), V(0, 0, -1), V(0, 0, 0), V(1, 2, 1))).z() ==
              Approx(-2.0).epsilon(1e-12));
    }
    SECTION("the plane x + y + z = 1.5 in the unit cube: the regular hexagon of side sqrt(2)/2") {
        const auto p = bdem::io::plane_in_box(V(0.5, 0.5, 0.5), V(1, 1, 1), V(0, 0, 0), V(1, 1, 1));
        REQUIRE(p.size() == 6);
        for (std::size_t k = 0; k < 6; ++k) {
            CHECK(p[k].sum() == Approx(1.5).epsilon(1e-12));
            CHECK((p[k] - p[(k + 1) % 6]).norm() == Approx(std::sqrt(0.5)).epsilon(1e-12));
        }
        const V a = vector_area(p);
        CHECK(a.norm() == Approx(3 * std::sqrt(3.0) / 4).epsilon(1e-12));
        CHECK(a.normalized().dot(V(1, 1, 1).normalized()) == Approx(1).epsilon(1e-12));
    }
    SECTION("a plane on a face of the box gives the face; a plane through one corner or outside gives nothing") {
        const auto p = bdem::io::plane_in_box(V(0, 0.4, 0.4), V(1, 0, 0), V(0, 0, 0), V(1, 1, 1));
        REQUIRE(p.size() == 4);
        CHECK(vector_area(p).x() == Approx(1.0).epsilon(1e-12));
        CHECK(bdem::io::plane_in_box(V(0, 0, 0), V(1, 1, 1), V(0, 0, 0), V(1, 1, 1)).empty());
        CHECK(bdem::io::plane_in_box(V(0, 0, 2), V(0, 0, 1), V(0, 0, 0), V(1, 1, 1)).empty());
    }
    SECTION("bad input is refused") {
        CHECK_THROWS_AS(bdem::io::plane_in_box(V(0, 0, 0), V(0, 0, 0), V(0, 0, 0), V(1, 1, 1)), bdem::Error);
        CHECK_THROWS_AS(bdem::io::plane_in_box(V(0, 0, 0), V(0, 0, 1), V(0, 0, 0), V(1, -1, 1)), bdem::Error);
    }
}

TEST_CASE("The faces of a box wall run counter-clockwise seen from outside and close it") {
    const Eigen::Vector3d c(1, 2, 3), h(0.5, 0.25, 2);
    const auto faces = bdem::io::box_faces(c, h);
    Eigen::Vector3d total = Eigen::Vector3d::Zero();
    for (const auto& f : faces) {
        const std::vector<Eigen::Vector3d> p(f.begin(), f.end());
        const Eigen::Vector3d a = vector_area(p), mid = 0.25 * (p[0] + p[1] + p[2] + p[3]);
        CHECK(a.dot(mid - c) > 0);  // outward
        total += a;
    }
    CHECK(total.norm() == Approx(0).margin(1e-12));  // a closed surface
    // the areas of the faces: 2 (0.5 x 4 + 1 x 4 + 1 x 0.5) x 2 = 17 m^2 in all
    double area = 0;
    for (const auto& f : faces) area += vector_area(std::vector<Eigen::Vector3d>(f.begin(), f.end())).norm();
    CHECK(area == Approx(2 * (0.5 * 4 + 1 * 4 + 1 * 0.5)).epsilon(1e-12));
}

TEST_CASE("The walls of a scene are written as polygons with their index and force per cell") {
    TempDir dir;
    bdem::PlaneWalls<double> walls;
    walls.add_box(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 1, 2), 1e6, 0.5);  // 6 planes
    walls.add_solid_box("sleeper", Eigen::Vector3d(0.5, 0.5, 1.5), Eigen::Vector3d(0.2, 0.5, 0.1), Eigen::Vector3d(0, 0, -1), 1e6, 0.5,
                        Eigen::Vector3d(0, 0, -0.01));
    walls[6].force = Eigen::Vector3d(0, 0, 250.0);  // the particles push the sleeper up
    bdem::System<double> sys;
    sys.add(Eigen::Vector3d(0.5, 0.5, 0.5), 0.1, 1.0);
    sys.add(Eigen::Vector3d(0.5, 0.5, 1.2), 0.1, 1.0);
    const auto d = bdem::io::walls_vtk(walls, sys, 0.0);
    REQUIRE(d.size() == 6 + 6);
    bdem::io::write_vtu(dir / "walls.vtu", d);
    const auto vtu = parse_vtu(read_text(dir / "walls.vtu"));
    CHECK(vtu.piece_attrs.at("NumberOfCells") == "12");
    CHECK(vtu.piece_attrs.at("NumberOfPoints") == std::to_string(d.points()));
    const auto wall = vtu.arrays.at("wall").as<double>();
    CHECK(wall == std::vector<double>{0, 1, 2, 3, 4, 5, 6, 6, 6, 6, 6, 6});
    const auto fn = vtu.arrays.at("normal_force_n").as<double>();
    CHECK(fn[6] == 250.0);  // -force . (0, 0, -1)
    CHECK(fn[0] == 0.0);
    const auto v = vtu.arrays.at("velocity_m_per_s").as<double>();
    CHECK(v[3 * 11 + 2] == -0.01);
    for (auto t : vtu.arrays.at("types").as<std::uint8_t>()) CHECK(t == 7);
    const auto offs = vtu.arrays.at("offsets").as<std::int64_t>();
    CHECK(offs.back() == std::int64_t(d.points()));
    // the particles span [0.4, 0.6]^2 x [0.4, 1.3], the sleeper [0.3, 0.7] x [0, 1] x [1.4, 1.6]; with
    // the feet of their centre (0.5, 0.5, 1) on the six planes the planes are cut by [0, 1]^2 x [0, 2]:
    // each is its face of the box
    std::vector<std::vector<Eigen::Vector3d>> polys;
    const auto& xyz = d.positions_xyz();
    std::int64_t begin = 0;
    for (std::int64_t end : d.offsets()) {
        polys.emplace_back();
        for (std::int64_t k = begin; k < end; ++k) polys.back().emplace_back(xyz[3 * k], xyz[3 * k + 1], xyz[3 * k + 2]);
        begin = end;
    }
    const double face_area[6] = {2, 2, 2, 2, 1, 1};  // xmin, xmax, ymin, ymax, zmin, zmax
    for (int w = 0; w < 6; ++w) {
        const Eigen::Vector3d a = vector_area(polys[std::size_t(w)]);
        CHECK(a.norm() == Approx(face_area[w]).epsilon(1e-12));
        CHECK(a.normalized().dot(walls[std::size_t(w)].normal) == Approx(1).epsilon(1e-12));  // seen from inside
    }
    CHECK_THROWS_AS(bdem::io::walls_vtk(walls, sys, -1.0), bdem::InvalidParameter);
}

// ---- JSON --------------------------------------------------------------------------

TEST_CASE("JSON summary values round-trip exactly and keep their insertion order") {
    TempDir dir;
    bdem::io::JsonSummary j;
    j.set("porosity", 0.3815423);
    j.set("third", 1.0 / 3.0);
    j.set("whole", 2.0);
    j.set("particles", std::size_t{12345});
    j.set("seed", 18446744073709551615ULL);
    j.set("offset", -7);
    j.set("big", std::int64_t{-9007199254740993});
    j.set("converged", true);
    j.set("model", "hertz-mindlin");
    j.set("label", std::string("box"));
    CHECK(j.size() == 10);
    j.write(dir / "summary.json");

    const std::string text = read_text(dir / "summary.json");
    CHECK(text.find("\"porosity\"") < text.find("\"third\""));
    CHECK(text.find("\"whole\": 2.0") != std::string::npos);
    CHECK(text == j.str());

    const auto m = bdem::io::read_flat_json(dir / "summary.json");
    CHECK(m.size() == 10);
    CHECK(same_bits(std::get<double>(m.at("porosity")), 0.3815423));
    CHECK(same_bits(std::get<double>(m.at("third")), 1.0 / 3.0));
    CHECK(std::get<double>(m.at("whole")) == 2.0);
    CHECK(std::get<std::int64_t>(m.at("particles")) == 12345);
    CHECK(std::get<std::int64_t>(m.at("offset")) == -7);
    CHECK(std::get<std::int64_t>(m.at("big")) == -9007199254740993);
    CHECK(bdem::io::json_number(m.at("seed")) == 18446744073709551615.0);  // beyond int64
    CHECK(std::get<bool>(m.at("converged")) == true);
    CHECK(std::get<std::string>(m.at("model")) == "hertz-mindlin");
    CHECK(std::get<std::string>(m.at("label")) == "box");
}

TEST_CASE("JSON refuses NaN and infinity, naming the key") {
    bdem::io::JsonSummary j;
    CHECK_THROWS_WITH(j.set("mean_force", std::nan("")), Contains("'mean_force'"));
    CHECK_THROWS_AS(j.set("x", std::numeric_limits<double>::infinity()), bdem::Error);
    CHECK_THROWS_AS(j.set("x", -std::numeric_limits<double>::infinity()), bdem::Error);
    CHECK(j.size() == 0);
    CHECK(j.str() == "{}\n");
}

TEST_CASE("JSON strings and keys are escaped and read back unchanged") {
    bdem::io::JsonSummary j;
    const std::string nasty = "quote \" backslash \\ newline \n tab \t bell \x07 umlaut \xC3\xBC";
    j.set("text", nasty);
    j.set("key \"with\" quotes", 1);
    const std::string s = j.str();
    CHECK(s.find("\\\"") != std::string::npos);
    CHECK(s.find("\\n") != std::string::npos);
    CHECK(s.find("\\u0007") != std::string::npos);
    CHECK(s.find('\n', s.find("\"text\"")) > s.find("umlaut"));  // no raw newline in the value
    const auto m = bdem::io::parse_flat_json(s);
    CHECK(std::get<std::string>(m.at("text")) == nasty);
    CHECK(std::get<std::int64_t>(m.at("key \"with\" quotes")) == 1);
    CHECK(std::get<std::string>(bdem::io::parse_flat_json(R"({"u": "\u00fc\ud83d\ude00"})").at("u")) ==
          "\xC3\xBC\xF0\x9F\x98\x80");
    CHECK_THROWS_AS(bdem::io::parse_flat_json("{\"a\": [1]}"), bdem::Error);
    CHECK_THROWS_AS(bdem::io::parse_flat_json("{\"a\": 1,}"), bdem::Error);
}

TEST_CASE("Setting a JSON key again replaces its value in place") {
    bdem::io::JsonSummary j;
    j.set("a", 1);
    j.set("b", 2);
    j.set("a", "changed");
    CHECK(j.size() == 2);
    CHECK(j.str() == "{\n  \"a\": \"changed\",\n  \"b\": 2\n}\n");
}

// ---- CLI ---------------------------------------------------------------------------

namespace {

struct Scene {
    bdem::app::CommonOptions common;
    double radius = 0.025;
    double friction = 0.6;
    int layers = 3;
    std::size_t particles = 1000;
    std::string model = "hertz";
    std::string label = "";
    bool dry = false;
    bdem::app::Cli cli{"box_fill", "Fills a box with ballast grains."};

    Scene() {
        bdem::app::add_common_options(cli, common);
        cli.option("--radius", radius, "m", "mean grain radius", std::pair{0.001, 0.1});
        cli.option("friction", friction, "", "friction coefficient",
                   std::pair{0.0, std::numeric_limits<double>::infinity()});
        cli.option("--layers", layers, "", "number of layers", std::pair{1, 50});
        cli.option("--particles", particles, "", "number of grains");
        cli.choice("--model", model, {"hertz", "linear"}, "contact model");
        cli.option("--label", label, "", "free text for the summary");
        cli.option("--dry-run", dry, "set up the scene but do not integrate");
    }
    bdem::app::Cli::Result parse(std::initializer_list<std::string> args) {
        Args a(args);
        std::ostringstream help;
        return cli.parse(a.argc(), a.argv(), help);
    }
};

}  // namespace

TEST_CASE("Command-line options keep their defaults when not given") {
    Scene s;
    CHECK(s.parse({}) == bdem::app::Cli::Result::run);
    CHECK(s.radius == 0.025);
    CHECK(s.common.out == "out");
    CHECK(s.common.seed == 1);
    CHECK(s.common.threads == 0);
    CHECK(s.common.vtk_every == 0);
    CHECK_FALSE(s.common.quiet);
    CHECK_FALSE(s.cli.was_set("--radius"));
}

TEST_CASE("Command-line values are accepted as --flag=value and as --flag value") {
    Scene s;
    s.parse({"--radius=0.01", "--layers", "7", "--out", "/tmp/run 1", "--seed=42",
             "--vtk-every", "2e3", "--friction", "1e-3", "--particles=+12", "--label="});
    CHECK(s.radius == 0.01);
    CHECK(s.layers == 7);
    CHECK(s.common.out == "/tmp/run 1");
    CHECK(s.common.seed == 42);
    CHECK(s.common.vtk_every == 2000);
    CHECK(s.friction == 1e-3);
    CHECK(s.particles == 12);
    CHECK(s.label.empty());
    CHECK(s.cli.was_set("radius"));
    CHECK(s.cli.was_set("--layers"));
    CHECK_FALSE(s.cli.was_set("--threads"));

    Scene t;  // the last occurrence wins; negative numbers are values, not flags
    double offset = 0;
    t.cli.option("--offset", offset, "m", "vertical offset");
    t.parse({"--layers=2", "--layers=4", "--offset", "-0.5"});
    CHECK(t.layers == 4);
    CHECK(offset == -0.5);
}

TEST_CASE("The values of the options left at their defaults are saved and restored without counting as given") {
    Scene a;
    a.parse({"--radius=0.01", "--dry-run"});
    const auto saved = a.cli.unset_values();  // everything but --radius and --dry-run
    CHECK(std::find(saved.begin(), saved.end(), "--friction=0.6") != saved.end());
    CHECK(std::find(saved.begin(), saved.end(), "--label=") != saved.end());
    for (const auto& e : saved) {
        CHECK(e.rfind("--radius=", 0) != 0);
        CHECK(e.rfind("--dry-run=", 0) != 0);
    }
    // a build whose defaults differ restores the saved ones; the given flags still come from the command line
    Scene b;
    b.friction = 0.3;
    b.layers = 9;
    b.cli.apply_values(saved);
    b.parse({"--radius=0.01", "--dry-run"});
    CHECK(b.friction == 0.6);
    CHECK(b.layers == 3);
    CHECK(b.radius == 0.01);
    CHECK(b.dry);
    CHECK_FALSE(b.cli.was_set("--friction"));
    CHECK(b.cli.was_set("--radius"));
    Scene c;
    CHECK_THROWS_WITH(c.cli.apply_values({"--no-such-flag=1"}), Catch::Contains("--no-such-flag"));
    CHECK_THROWS_WITH(c.cli.apply_values({"--layers=99"}), Catch::Contains("--layers"));
}

TEST_CASE("Malformed numbers are rejected with a message naming flag and value") {
    Scene s;
    for (const std::string bad : {"12abc", "", "nan", "inf", "-inf", "1e", "0x10", " 1", "1,5"})
        CHECK_THAT(cli_error(s.cli, {"--radius=" + bad}),
                   Contains("--radius") && Contains("'" + bad + "'") && Contains("number"));
    CHECK_THAT(cli_error(s.cli, {"--radius", "1e999"}), Contains("'1e999'"));
    CHECK_THAT(cli_error(s.cli, {"--radius"}), Contains("missing value for --radius"));
    CHECK_THAT(cli_error(s.cli, {"--radius", "--layers=2"}), Contains("missing value"));
    CHECK(s.radius == 0.025);
}

TEST_CASE("Out-of-range values are rejected with the valid range and unit") {
    Scene s;
    CHECK(cli_error(s.cli, {"--radius=0.5"}) ==
          "invalid value '0.5' for --radius: must be in [0.001, 0.1] m");
    CHECK_THAT(cli_error(s.cli, {"--friction=-1"}), Contains("must be >= 0"));
    CHECK_THAT(cli_error(s.cli, {"--layers=0"}), Contains("must be in [1, 50]"));
    CHECK_THAT(cli_error(s.cli, {"--threads=-1"}), Contains("--threads"));
    CHECK_THAT(cli_error(s.cli, {"--vtk-every=-5"}), Contains("must be >= 0 steps"));
    CHECK(cli_error(s.cli, {"--radius=0.1"}).empty());  // bounds are inclusive
    CHECK(cli_error(s.cli, {"--radius=1e-3"}).empty());
}

TEST_CASE("Integer options reject fractional and out-of-type-range values") {
    Scene s;
    CHECK(cli_error(s.cli, {"--layers=2.5"}) == "invalid value '2.5' for --layers: expected an integer");
    CHECK_THAT(cli_error(s.cli, {"--layers=3abc"}), Contains("expected an integer"));
    // outside the type: the option's own range when it has one, else the type's
    CHECK(cli_error(s.cli, {"--layers=99999999999"}) == "invalid value '99999999999' for --layers: must be in [1, 50]");
    CHECK_THAT(cli_error(s.cli, {"--particles=-1"}), Contains("must be an integer in [0, "));
    std::size_t stones = 20;
    bdem::app::Cli u("p", "");
    u.option("--stones", stones, "", "", std::pair<std::size_t, std::size_t>{10, 10000000});
    CHECK(cli_error(u, {"--stones=-5"}) == "invalid value '-5' for --stones: must be in [10, 10000000]");
    CHECK(cli_error(u, {"--stones=1e30"}) == "invalid value '1e30' for --stones: must be in [10, 10000000]");
    CHECK(cli_error(u, {"--stones=2.5"}) == "invalid value '2.5' for --stones: expected an integer");
    CHECK_THAT(cli_error(s.cli, {"--seed=1e30"}), Contains("--seed"));
    CHECK(cli_error(s.cli, {"--seed=18446744073709551615"}).empty());
    CHECK(s.common.seed == 18446744073709551615ULL);
    CHECK(cli_error(s.cli, {"--layers=4.0"}).empty());
    CHECK(s.layers == 4);

    long long big = 0;
    bdem::app::Cli c("p", "");
    c.option("--big", big, "", "");
    CHECK(cli_error(c, {"--big=-9223372036854775808"}).empty());
    CHECK(big == std::numeric_limits<long long>::min());
}

TEST_CASE("Unknown flags are rejected with a suggestion of the closest flag") {
    Scene s;
    CHECK(cli_error(s.cli, {"--radus=0.01"}) ==
          "unknown option '--radus'; did you mean '--radius'?");
    CHECK_THAT(cli_error(s.cli, {"--vtk_every", "3"}), Contains("did you mean '--vtk-every'?"));
    CHECK_THAT(cli_error(s.cli, {"--hepl"}), Contains("did you mean '--help'?"));
    CHECK_THAT(cli_error(s.cli, {"--dry"}), Contains("did you mean '--dry-run'?"));
    CHECK_THAT(cli_error(s.cli, {"-seed", "3"}), Contains("did you mean '--seed'?"));
    CHECK_THAT(cli_error(s.cli, {"--completely-different"}),
               Contains("unknown option '--completely-different'") && Contains("--help") &&
                   !Contains("did you mean"));
}

TEST_CASE("Positional arguments are rejected") {
    Scene s;
    CHECK_THAT(cli_error(s.cli, {"input.txt"}), Contains("unexpected argument 'input.txt'"));
    CHECK_THAT(cli_error(s.cli, {"--quiet", "false"}),
               Contains("unexpected argument 'false'") && Contains("--quiet=false"));
    CHECK_THAT(cli_error(s.cli, {"--"}), Contains("unexpected argument '--'"));
}

TEST_CASE("Switch options are set by presence or by an explicit true/false value") {
    Scene s;
    s.parse({"--quiet"});
    CHECK(s.common.quiet);
    s.parse({"--quiet=false", "--dry-run=yes"});
    CHECK_FALSE(s.common.quiet);
    CHECK(s.dry);
    CHECK_THAT(cli_error(s.cli, {"--quiet=maybe"}),
               Contains("'maybe'") && Contains("--quiet") && Contains("true or false"));
}

TEST_CASE("Choice options accept only the listed values") {
    Scene s;
    s.parse({"--model", "linear"});
    CHECK(s.model == "linear");
    CHECK(cli_error(s.cli, {"--model=hooke"}) ==
          "invalid value 'hooke' for --model: must be one of: hertz, linear");
    std::string bad_default = "other";
    CHECK_THROWS_AS(s.cli.choice("--bad", bad_default, {"a", "b"}, ""), std::logic_error);
    double dup = 0;
    CHECK_THROWS_AS(s.cli.option("--radius", dup, "m", ""), std::logic_error);
}

TEST_CASE("--help lists every flag with its default value, unit and description") {
    Scene s;
    s.common.seed = 999;  // changed after registration: the help shows the registered default
    Args a({"--layers=5", "--help"});
    std::ostringstream out;
    CHECK(s.cli.parse(a.argc(), a.argv(), out) == bdem::app::Cli::Result::help_shown);
    const std::string help = out.str();
    CHECK_THAT(help, Contains("usage: box_fill [options]"));
    CHECK_THAT(help, Contains("Fills a box with ballast grains."));
    CHECK_THAT(help, Contains("--help"));
    for (const char* flag : {"--out", "--seed", "--threads", "--vtk-every", "--quiet", "--radius",
                             "--friction", "--layers", "--particles", "--model", "--label",
                             "--dry-run"})
        CHECK_THAT(help, Contains(std::string("\n  ") + flag));
    CHECK_THAT(help, Contains("--radius <m>"));
    CHECK_THAT(help, Contains("mean grain radius (default: 0.025 m; in [0.001, 0.1] m)"));
    CHECK_THAT(help, Contains("random seed (default: 1)"));
    CHECK_THAT(help, Contains("--out <dir>"));
    CHECK_THAT(help, Contains("(default: out)"));
    CHECK_THAT(help, Contains("(default: 0 steps; >= 0 steps)"));
    CHECK_THAT(help, Contains("(switch; default: false)"));
    CHECK_THAT(help, Contains("(default: hertz; one of: hertz, linear)"));
    CHECK_THAT(help, Contains("(default: \"\")"));
    CHECK(s.layers == 3);  // nothing is applied when the help is shown

    // Every registered option appears in values(), with the current value.
    const auto values = s.cli.values();
    CHECK(values.size() == 12);
    CHECK(values.front() == std::pair<std::string, std::string>{"--out", "out"});
}

TEST_CASE("run_main maps usage errors to exit code 2 and runtime errors to 1") {
    std::ostringstream err;
    CHECK(bdem::app::run_main("prog", [] { return 0; }, err) == 0);
    CHECK(bdem::app::run_main("prog", [] { return 3; }, err) == 3);
    CHECK(err.str().empty());

    CHECK(bdem::app::run_main(
              "prog", []() -> int { throw bdem::app::CliError("unknown option '--x'"); }, err) == 2);
    CHECK(err.str() == "prog: error: unknown option '--x'\n");

    err.str("");
    CHECK(bdem::app::run_main(
              "prog", []() -> int { bdem::throw_invalid("radius", -1, "> 0", "m"); }, err) == 2);
    CHECK_THAT(err.str(), Contains("prog: error: invalid parameter 'radius'"));

    err.str("");
    CHECK(bdem::app::run_main("prog", []() -> int { throw bdem::Error("disk full"); }, err) == 1);
    CHECK(err.str() == "prog: error: disk full\n");
    CHECK(bdem::app::run_main("prog", []() -> int { throw std::bad_alloc(); }, err) == 1);
    CHECK(bdem::app::run_main("prog", []() -> int { throw 42; }, err) == 1);

    // A typical main: parse errors from inside the body become exit code 2.
    err.str("");
    Scene s;
    Args a({"--radius=abc"});
    const int code = bdem::app::run_main(
        "box_fill",
        [&] {
            if (s.cli.parse(a.argc(), a.argv()) == bdem::app::Cli::Result::help_shown) return 0;
            return 0;
        },
        err);
    CHECK(code == 2);
    CHECK_THAT(err.str(), Contains("box_fill: error: invalid value 'abc' for --radius"));
}
