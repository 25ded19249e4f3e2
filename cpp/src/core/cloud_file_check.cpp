// Header checks of PLY and PCD files (see the header). Each header is parsed here on its own,
// without PCL, only as far as needed to know how many bytes its body must have at least: a
// binary record's size is the sum of its properties' sizes, an ASCII record takes at least two
// bytes a value ("0 " or "0\n").
#include "taskgrasp/core/cloud_file_check.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <charconv>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

#include "taskgrasp/core/error.hpp"

namespace taskgrasp {
namespace {

std::string kind_of(mode_t mode) {
    if (S_ISDIR(mode)) return "a directory";
    if (S_ISFIFO(mode)) return "a FIFO (named pipe)";
    if (S_ISCHR(mode) || S_ISBLK(mode)) return "a device";
    if (S_ISSOCK(mode)) return "a socket";
    return "not a regular file";
}

/// Lines of the header up to and including `end_line` (at most kMaxCloudHeaderBytes), and the
/// byte offset where the body starts.
struct Header {
    std::vector<std::string> lines;
    std::uintmax_t body_offset = 0;
    bool complete = false;
};

Header read_header(const std::string& path, bool (*is_last)(const std::string&)) {
    std::ifstream is(path, std::ios::binary);
    if (!is) throw IoError("cannot open '" + path + "' for reading");
    Header h;
    std::string line;
    while (h.body_offset < kMaxCloudHeaderBytes && std::getline(is, line)) {
        h.body_offset += line.size() + 1;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        h.lines.push_back(line);
        if (is_last(line)) {
            h.complete = true;
            break;
        }
    }
    return h;
}

std::vector<std::string> words(const std::string& line) {
    std::istringstream ss(line);
    std::vector<std::string> out;
    std::string w;
    while (ss >> w) out.push_back(w);
    return out;
}

/// A non-negative decimal count, else MalformedFile naming `what`.
std::uint64_t parse_count(const std::string& text, const std::string& what, const std::string& path) {
    std::uint64_t v = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
    if (ec != std::errc() || end != text.data() + text.size()) {
        throw MalformedFile("'" + path + "': " + what + " must be a non-negative whole number, got '" +
                            text + "'");
    }
    return v;
}

void check_points_bound(std::uint64_t points, const std::string& path) {
    if (points > kMaxCloudPoints) {
        throw ResourceLimit("'" + path + "' declares " + std::to_string(points) + " points; at most " +
                            std::to_string(kMaxCloudPoints) + " are read");
    }
}

/// MalformedFile unless `records` records of at least `record_bytes` bytes fit in `body` bytes.
void check_fits(std::uint64_t records, std::uint64_t record_bytes, std::uintmax_t body, const std::string& what,
                const std::string& path) {
    if (record_bytes != 0 && records > body / record_bytes) {
        throw MalformedFile("'" + path + "' declares " + std::to_string(records) + " " + what +
                            " but only " + std::to_string(body) + " bytes follow its header (at least " +
                            std::to_string(record_bytes) + " bytes a record)");
    }
}

int ply_type_size(const std::string& t) {
    static const std::map<std::string, int> sizes = {
        {"char", 1},  {"int8", 1},   {"uchar", 1},  {"uint8", 1},   {"short", 2},  {"int16", 2},
        {"ushort", 2}, {"uint16", 2}, {"int", 4},    {"int32", 4},   {"uint", 4},   {"uint32", 4},
        {"float", 4}, {"float32", 4}, {"double", 8}, {"float64", 8}};
    const auto it = sizes.find(t);
    return it == sizes.end() ? 0 : it->second;
}

/// A header line as it may be quoted in a message: printable ASCII, other bytes as \xNN, at
/// most 80 characters (the line is the file's, not ours).
std::string quoted(const std::string& line) {
    static const char* hex = "0123456789abcdef";
    std::string out;
    for (const char c : line) {
        const auto u = static_cast<unsigned char>(c);
        if (out.size() >= 80) return out + "...";
        if (u >= 0x20 && u < 0x7f) {
            out += c;
        } else {
            out += "\\x";
            out += hex[u >> 4];
            out += hex[u & 15];
        }
    }
    return out;
}

/// PCL's ASCII PCD reader indexes a row's values by the header's count without checking the
/// row (a short row crashes it): every one of the first `points` rows must hold `values` values.
void check_ascii_rows(const std::string& path, std::uintmax_t offset, std::uint64_t points, std::uint64_t values) {
    std::ifstream is(path, std::ios::binary);
    is.seekg(static_cast<std::streamoff>(offset));
    std::string line;
    std::uint64_t row = 0;
    while (row < points && std::getline(is, line)) {
        std::istringstream ss(line);
        std::uint64_t n = 0;
        std::string v;
        while (n <= values && ss >> v) ++n;
        if (n == 0) continue;  // blank lines are skipped by PCL too
        if (n != values) {
            throw MalformedFile("'" + path + "': PCD data row " + std::to_string(row + 1) + " holds " +
                                (n > values ? "more than " + std::to_string(values) : std::to_string(n)) +
                                " values; the header's fields and counts say " + std::to_string(values));
        }
        ++row;
    }
    if (row < points) {
        throw MalformedFile("'" + path + "': " + std::to_string(row) + " PCD data rows for the header's " +
                            std::to_string(points) + " points");
    }
}

bool ply_last(const std::string& line) { return line == "end_header"; }
bool pcd_last(const std::string& line) { return line.rfind("DATA", 0) == 0; }

}  // namespace

std::uintmax_t check_regular_file(const std::string& path, const std::string& what) {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) {
        const int err = errno;
        struct stat lst {};
        if (err == ELOOP) throw IoError(what + " '" + path + "': a symbolic-link loop");
        if (err == ENOENT && ::lstat(path.c_str(), &lst) == 0) {
            throw IoError(what + " '" + path + "': a symbolic link to a missing file");
        }
        if (err == ENOENT) throw IoError("cannot read '" + path + "': no such file");
        throw IoError(what + " '" + path + "' cannot be read: " + std::strerror(err));
    }
    if (!S_ISREG(st.st_mode)) {
        throw IoError(what + " '" + path + "' is " + kind_of(st.st_mode) + ", not a regular file");
    }
    std::ifstream probe(path, std::ios::binary);
    if (!probe) throw IoError(what + " '" + path + "' cannot be read: " + std::strerror(errno));
    return static_cast<std::uintmax_t>(st.st_size);
}

std::uint64_t check_ply_header(const std::string& path) {
    const std::uintmax_t size = check_regular_file(path, "point cloud file");
    const Header h = read_header(path, ply_last);
    if (h.lines.empty() || h.lines[0] != "ply") {
        throw MalformedFile("'" + path + "' is not a PLY file: it does not start with 'ply'");
    }
    if (!h.complete) throw MalformedFile("'" + path + "' is not a PLY file: no end_header in its first 64 KiB");
    const std::uintmax_t body = size > h.body_offset ? size - h.body_offset : 0;
    bool ascii = false, have_format = false;
    struct Element {
        std::string name;
        std::uint64_t count = 0;
        std::uint64_t bytes = 0;  // binary record size (lists: their count field only)
        std::uint64_t values = 0;
    };
    std::vector<Element> elements;
    for (std::size_t i = 1; i < h.lines.size(); ++i) {
        const auto w = words(h.lines[i]);
        if (w.empty() || w[0] == "comment" || w[0] == "obj_info" || w[0] == "end_header") continue;
        if (w[0] == "format") {
            if (w.size() != 3 || (w[1] != "ascii" && w[1] != "binary_little_endian" && w[1] != "binary_big_endian")) {
                throw MalformedFile("'" + path + "': PLY format must be ascii, binary_little_endian or "
                                    "binary_big_endian, got '" + quoted(h.lines[i]) + "'");
            }
            ascii = w[1] == "ascii";
            have_format = true;
        } else if (w[0] == "element") {
            if (w.size() != 3) throw MalformedFile("'" + path + "': bad PLY element line '" + quoted(h.lines[i]) + "'");
            elements.push_back({w[1], parse_count(w[2], "the count of element '" + quoted(w[1]) + "'", path)});
        } else if (w[0] == "property") {
            if (elements.empty()) throw MalformedFile("'" + path + "': PLY property before any element");
            Element& e = elements.back();
            const bool list = w.size() == 5 && w[1] == "list";
            if (!list && w.size() != 3) throw MalformedFile("'" + path + "': bad PLY property line '" + quoted(h.lines[i]) + "'");
            const int s = ply_type_size(w[list ? 2 : 1]);
            if (s == 0 || (list && ply_type_size(w[3]) == 0)) {
                throw MalformedFile("'" + path + "': unknown PLY property type in '" + quoted(h.lines[i]) + "'");
            }
            if (list && e.name == "vertex") {
                throw MalformedFile("'" + path + "': vertex property '" + quoted(w[4]) + "' is a list; a point cloud's "
                                    "vertices have scalar properties");
            }
            e.bytes += static_cast<std::uint64_t>(s);
            e.values += 1;
        } else {
            throw MalformedFile("'" + path + "': unknown PLY header line '" + quoted(h.lines[i]) + "'");
        }
    }
    if (!have_format) throw MalformedFile("'" + path + "': the PLY header has no format line");
    std::uint64_t vertices = 0;
    bool have_vertex = false;
    for (const auto& e : elements) {
        if (e.name == "vertex") {
            vertices = e.count;
            have_vertex = true;
            check_points_bound(e.count, path);
        }
        // Records of every element must fit: the body holds them one after another.
        const std::uint64_t record = ascii ? std::max<std::uint64_t>(1, 2 * e.values) : e.bytes;
        check_fits(e.count, record, body, "'" + quoted(e.name) + "' records", path);
    }
    if (!have_vertex) throw MalformedFile("'" + path + "': the PLY header declares no vertex element");
    return vertices;
}

std::uint64_t check_pcd_header(const std::string& path) {
    const std::uintmax_t size = check_regular_file(path, "point cloud file");
    const Header h = read_header(path, pcd_last);
    // The keys in the order PCD v0.7 prescribes, each once (VERSION, COUNT and VIEWPOINT may be
    // left out): PCL's header parser crashes on an unknown line or keys out of order.
    static const std::vector<std::string> order = {"VERSION", "FIELDS", "SIZE",      "TYPE",   "COUNT",
                                                   "WIDTH",   "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
    std::map<std::string, std::vector<std::string>> keys;
    std::size_t next = 0;
    for (const auto& line : h.lines) {
        auto w = words(line);
        if (w.empty() || w[0][0] == '#') continue;
        const std::string key = w[0];
        std::size_t at = next;
        while (at < order.size() && order[at] != key) ++at;
        if (at == order.size()) {
            throw MalformedFile("'" + path + "': PCD header line '" + quoted(line) +
                                "' is unknown, repeated or out of order (VERSION, FIELDS, SIZE, TYPE, COUNT, "
                                "WIDTH, HEIGHT, VIEWPOINT, POINTS, DATA)");
        }
        next = at + 1;
        w.erase(w.begin());
        keys[key] = w;
    }
    // PCD v0.7 requires every one of these; PCL's reader crashes on some headers without WIDTH.
    const bool has_all = keys.count("FIELDS") && keys.count("SIZE") && keys.count("TYPE") && keys.count("DATA") &&
                         keys.count("WIDTH") && keys.count("HEIGHT") && keys.count("POINTS");
    if (!has_all || !h.complete) {
        throw MalformedFile("'" + path + "' is not a PCD file: its header lacks FIELDS, SIZE, TYPE, "
                            "WIDTH, HEIGHT, POINTS or DATA");
    }
    const auto& fields = keys["FIELDS"];
    const auto& sizes = keys["SIZE"];
    const auto& types = keys["TYPE"];
    std::vector<std::string> counts = keys.count("COUNT") ? keys["COUNT"] : std::vector<std::string>(fields.size(), "1");
    if (fields.empty() || sizes.size() != fields.size() || types.size() != fields.size() ||
        counts.size() != fields.size()) {
        throw MalformedFile("'" + path + "': PCD FIELDS, SIZE, TYPE and COUNT must list one entry a field");
    }
    std::uint64_t point_bytes = 0, values = 0;
    for (std::size_t i = 0; i < fields.size(); ++i) {
        const std::uint64_t s = parse_count(sizes[i], "SIZE of field '" + quoted(fields[i]) + "'", path);
        const std::uint64_t c = parse_count(counts[i], "COUNT of field '" + quoted(fields[i]) + "'", path);
        if (s != 1 && s != 2 && s != 4 && s != 8) {
            throw MalformedFile("'" + path + "': PCD SIZE of field '" + quoted(fields[i]) + "' must be 1, 2, 4 or 8");
        }
        if (types[i] != "F" && types[i] != "I" && types[i] != "U") {
            throw MalformedFile("'" + path + "': PCD TYPE of field '" + quoted(fields[i]) + "' must be F, I or U");
        }
        if (c < 1 || c > 1024) throw MalformedFile("'" + path + "': PCD COUNT of field '" + quoted(fields[i]) + "' must be 1 - 1024");
        point_bytes += s * c;
        values += c;
    }
    const std::uint64_t height = keys.count("HEIGHT") ? parse_count(keys["HEIGHT"].at(0), "HEIGHT", path) : 1;
    std::uint64_t points = 0;
    if (keys.count("WIDTH")) {
        const std::uint64_t width = parse_count(keys["WIDTH"].empty() ? "" : keys["WIDTH"][0], "WIDTH", path);
        check_points_bound(width, path);
        check_points_bound(height, path);
        points = width * height;
    }
    if (keys.count("POINTS")) {
        const std::uint64_t declared = parse_count(keys["POINTS"].empty() ? "" : keys["POINTS"][0], "POINTS", path);
        if (keys.count("WIDTH") && declared != points) {
            throw MalformedFile("'" + path + "': PCD POINTS (" + std::to_string(declared) +
                                ") is not WIDTH x HEIGHT (" + std::to_string(points) + ")");
        }
        points = declared;
    }
    check_points_bound(points, path);
    const auto& data = keys["DATA"];
    const std::string kind = data.empty() ? "" : data[0];
    const std::uintmax_t body = size > h.body_offset ? size - h.body_offset : 0;
    if (kind == "ascii") {
        check_fits(points, 2 * values, body, "points", path);
        check_ascii_rows(path, h.body_offset, points, values);
    } else if (kind == "binary") {
        check_fits(points, point_bytes, body, "points", path);
    } else if (kind == "binary_compressed") {
        // Two uint32 sizes, then the LZF data; the uncompressed size must be what the header says.
        std::ifstream is(path, std::ios::binary);
        is.seekg(static_cast<std::streamoff>(h.body_offset));
        std::uint32_t sz[2] = {0, 0};
        if (!is.read(reinterpret_cast<char*>(sz), sizeof(sz)) || sz[0] > body - sizeof(sz) ||
            static_cast<std::uint64_t>(sz[1]) != points * point_bytes) {
            throw MalformedFile("'" + path + "': its compressed PCD data does not match the header's " +
                                std::to_string(points) + " points of " + std::to_string(point_bytes) + " bytes");
        }
    } else {
        throw MalformedFile("'" + path + "': PCD DATA must be ascii, binary or binary_compressed");
    }
    return points;
}

}  // namespace taskgrasp
