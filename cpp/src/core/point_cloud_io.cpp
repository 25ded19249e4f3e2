// PLY and PCD files. Reading goes through PCL's parsers into a PCLPointCloud2 so that any field
// type (float32/float64/ints) and either normal naming (nx/ny/nz as in PLY tools and Open3D,
// normal_x/... as in PCL) is accepted. PLY is written here directly with nx/ny/nz float64
// properties, the names that Open3D, MeshLab and CloudCompare read; PCD through PCL with PCL's
// normal_x/... names, float64.
#include "taskgrasp/core/point_cloud_io.hpp"

#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>
#include <pcl/console/print.h>
#include <pcl/io/ply_io.h>

#include <algorithm>
#include <cmath>
#include <cctype>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>

#include "taskgrasp/core/cloud_file_check.hpp"
#include "taskgrasp/core/error.hpp"
#include "taskgrasp/core/raw_cloud_io.hpp"

namespace taskgrasp {
namespace {

enum class Format { kPly, kPcd };

Format format_of(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (ext == ".ply") return Format::kPly;
    if (ext == ".pcd") return Format::kPcd;
    throw InvalidInput("point cloud file '" + path + "' has extension '" + ext +
                       "'; accepted: .ply, .pcd");
}

std::optional<pcl::PCLPointField> find_field(const pcl::PCLPointCloud2& blob,
                                             std::initializer_list<const char*> names) {
    for (const char* name : names) {
        for (const auto& f : blob.fields) {
            if (f.name == name) return f;
        }
    }
    return std::nullopt;
}

double read_scalar(const std::uint8_t* p, std::uint8_t datatype) {
    switch (datatype) {
        case pcl::PCLPointField::INT8: { std::int8_t v; std::memcpy(&v, p, 1); return v; }
        case pcl::PCLPointField::UINT8: { std::uint8_t v; std::memcpy(&v, p, 1); return v; }
        case pcl::PCLPointField::INT16: { std::int16_t v; std::memcpy(&v, p, 2); return v; }
        case pcl::PCLPointField::UINT16: { std::uint16_t v; std::memcpy(&v, p, 2); return v; }
        case pcl::PCLPointField::INT32: { std::int32_t v; std::memcpy(&v, p, 4); return v; }
        case pcl::PCLPointField::UINT32: { std::uint32_t v; std::memcpy(&v, p, 4); return v; }
        case pcl::PCLPointField::FLOAT32: { float v; std::memcpy(&v, p, 4); return v; }
        case pcl::PCLPointField::FLOAT64: { double v; std::memcpy(&v, p, 8); return v; }
        default: throw MalformedFile("unsupported field datatype " + std::to_string(datatype));
    }
}

Points extract(const pcl::PCLPointCloud2& blob, const pcl::PCLPointField& fx,
               const pcl::PCLPointField& fy, const pcl::PCLPointField& fz) {
    const std::size_t n = static_cast<std::size_t>(blob.width) * blob.height;
    Points out(static_cast<Eigen::Index>(n), 3);
    const pcl::PCLPointField* fields[3] = {&fx, &fy, &fz};
    for (std::size_t i = 0; i < n; ++i) {
        const std::size_t row = i / blob.width, col = i % blob.width;
        const std::uint8_t* base =
            blob.data.data() + row * blob.row_step + col * blob.point_step;
        for (int c = 0; c < 3; ++c) {
            out(static_cast<Eigen::Index>(i), c) = read_scalar(base + fields[c]->offset,
                                                               fields[c]->datatype);
        }
    }
    return out;
}

void write_ply(const std::string& path, const PointCloud& cloud, bool binary) {
    std::ofstream os(path, std::ios::binary);
    if (!os) throw IoError("cannot open '" + path + "' for writing");
    os << "ply\nformat " << (binary ? "binary_little_endian" : "ascii")
       << " 1.0\ncomment written by taskgrasp\nelement vertex " << cloud.size() << "\n"
       << "property double x\nproperty double y\nproperty double z\n";
    if (cloud.has_normals()) {
        os << "property double nx\nproperty double ny\nproperty double nz\n";
    }
    os << "end_header\n";
    const int cols = cloud.has_normals() ? 6 : 3;
    os.precision(17);
    for (Eigen::Index i = 0; i < cloud.points.rows(); ++i) {
        double v[6];
        for (int c = 0; c < 3; ++c) v[c] = cloud.points(i, c);
        for (int c = 3; c < cols; ++c) v[c] = cloud.normals(i, c - 3);
        if (binary) {
            // Debian's targets are little-endian; the header states it.
            os.write(reinterpret_cast<const char*>(v), static_cast<std::streamsize>(cols * 8));
        } else {
            for (int c = 0; c < cols; ++c) os << v[c] << (c + 1 < cols ? ' ' : '\n');
        }
    }
    if (!os) throw IoError("writing '" + path + "' failed");
}

void write_pcd(const std::string& path, const PointCloud& cloud, bool binary) {
    pcl::PCLPointCloud2 blob;
    const char* names[6] = {"x", "y", "z", "normal_x", "normal_y", "normal_z"};
    const int cols = cloud.has_normals() ? 6 : 3;
    for (int c = 0; c < cols; ++c) {
        pcl::PCLPointField f;
        f.name = names[c];
        f.offset = static_cast<std::uint32_t>(8 * c);
        f.datatype = pcl::PCLPointField::FLOAT64;
        f.count = 1;
        blob.fields.push_back(f);
    }
    blob.width = static_cast<std::uint32_t>(cloud.size());
    blob.height = 1;
    blob.point_step = static_cast<std::uint32_t>(8 * cols);
    blob.row_step = blob.point_step * blob.width;
    blob.is_dense = true;
    blob.data.resize(blob.row_step);
    for (Eigen::Index i = 0; i < cloud.points.rows(); ++i) {
        double v[6];
        for (int c = 0; c < 3; ++c) v[c] = cloud.points(i, c);
        for (int c = 3; c < cols; ++c) v[c] = cloud.normals(i, c - 3);
        std::memcpy(blob.data.data() + i * blob.point_step, v, blob.point_step);
    }
    pcl::PCDWriter writer;
    // ASCII with 17 significant digits so that float64 values survive the round trip (PCL's
    // default is 8).
    const int status =
        binary ? writer.writeBinary(path, blob, Eigen::Vector4f::Zero(), Eigen::Quaternionf::Identity())
               : writer.writeASCII(path, blob, Eigen::Vector4f::Zero(), Eigen::Quaternionf::Identity(), 17);
    if (status < 0) {
        throw IoError("writing '" + path + "' failed");
    }
}

// PCL reports a bad file on its console (stderr) as well as by status; the typed error says it
// in one line, so PCL's console is kept for nothing below an error that is never shown. Set once
// when the library is loaded: the verbosity is PCL's global, shared by the perception module.
const bool kPclQuiet = [] {
    pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
    return true;
}();

}  // namespace

namespace {

// The header checks, PCL's parser and the x, y, z fields: what both readers share.
struct LoadedBlob {
    pcl::PCLPointCloud2 blob;
    Eigen::Vector4f origin = Eigen::Vector4f::Zero();
    Eigen::Quaternionf orientation = Eigen::Quaternionf::Identity();
    pcl::PCLPointField fx, fy, fz;
};

LoadedBlob load_blob(const std::string& path) {
    const Format format = format_of(path);
    (void)kPclQuiet;
    // The header's counts against the file's size before PCL allocates what they say.
    if (format == Format::kPly) {
        check_ply_header(path);
    } else {
        check_pcd_header(path);
    }
    LoadedBlob out;
    int status = -1;
    try {
        status = format == Format::kPly
                     ? pcl::io::loadPLYFile(path, out.blob, out.origin, out.orientation)
                     : pcl::io::loadPCDFile(path, out.blob, out.origin, out.orientation);
    } catch (const std::exception& e) {
        throw MalformedFile("'" + path + "' is not a readable point cloud: " + e.what());
    }
    if (status < 0) {
        throw MalformedFile("'" + path + "' is not a valid " +
                            (format == Format::kPly ? "PLY" : "PCD") + " point cloud file");
    }
    const auto fx = find_field(out.blob, {"x"}), fy = find_field(out.blob, {"y"}),
               fz = find_field(out.blob, {"z"});
    if (!fx || !fy || !fz) {
        throw MalformedFile("'" + path + "' has no x, y, z fields; a point cloud needs them");
    }
    const std::size_t expected = static_cast<std::size_t>(out.blob.row_step) * out.blob.height;
    if (out.blob.data.size() < expected || out.blob.point_step == 0) {
        throw MalformedFile("'" + path + "' is truncated: " + std::to_string(out.blob.data.size()) +
                            " data bytes for " +
                            std::to_string(out.blob.width * out.blob.height) + " points");
    }
    out.fx = *fx;
    out.fy = *fy;
    out.fz = *fz;
    return out;
}

Points extract_normals(const pcl::PCLPointCloud2& blob) {
    const auto nx = find_field(blob, {"nx", "normal_x"}), ny = find_field(blob, {"ny", "normal_y"}),
               nz = find_field(blob, {"nz", "normal_z"});
    if (nx && ny && nz) return extract(blob, *nx, *ny, *nz);
    return Points(0, 3);
}

// Whether the PCD header states a VIEWPOINT: PCL reports the default pose for a header without
// one, and a caller must know whether the sensor origin was given or assumed.
bool pcd_has_viewpoint(const std::string& path) {
    std::ifstream is(path, std::ios::binary);
    std::string line;
    std::size_t read = 0;
    while (read < kMaxCloudHeaderBytes && std::getline(is, line)) {
        read += line.size() + 1;
        if (line.rfind("VIEWPOINT", 0) == 0) return true;
        if (line.rfind("DATA", 0) == 0) return false;
    }
    return false;
}

const char* type_name(std::uint8_t datatype) {
    switch (datatype) {
        case pcl::PCLPointField::INT8: return "int8";
        case pcl::PCLPointField::UINT8: return "uint8";
        case pcl::PCLPointField::INT16: return "int16";
        case pcl::PCLPointField::UINT16: return "uint16";
        case pcl::PCLPointField::INT32: return "int32";
        case pcl::PCLPointField::UINT32: return "uint32";
        case pcl::PCLPointField::FLOAT32: return "float32";
        case pcl::PCLPointField::FLOAT64: return "float64";
        default: return "unknown";
    }
}

}  // namespace

PointCloud read_point_cloud(const std::string& path) {
    const LoadedBlob b = load_blob(path);
    PointCloud cloud;
    cloud.points = extract(b.blob, b.fx, b.fy, b.fz);
    cloud.normals = extract_normals(b.blob);
    return cloud;
}

RawCloudFile read_raw_point_cloud(const std::string& path) {
    const LoadedBlob b = load_blob(path);
    RawCloudFile out;
    out.points = extract(b.blob, b.fx, b.fy, b.fz);
    out.normals = extract_normals(b.blob);
    out.width = b.blob.width;
    out.height = b.blob.height;
    out.has_viewpoint = format_of(path) == Format::kPcd && pcd_has_viewpoint(path);
    out.viewpoint_origin = b.origin.head<3>().cast<double>();
    out.viewpoint_orientation = {b.orientation.w(), b.orientation.x(), b.orientation.y(),
                                 b.orientation.z()};
    out.xyz_type = type_name(b.fx.datatype);
    return out;
}

void write_raw_pcd(const std::string& path, const Points& points, std::uint32_t width,
                   std::uint32_t height, const Eigen::Vector3d& viewpoint_origin,
                   const Eigen::Vector4d& viewpoint_orientation, bool float32) {
    if (format_of(path) != Format::kPcd) {
        throw InvalidInput("write_raw_pcd writes .pcd files, got '" + path + "'");
    }
    if (width == 0 || height == 0 ||
        static_cast<std::uint64_t>(width) * height != static_cast<std::uint64_t>(points.rows())) {
        throw InvalidInput("write_raw_pcd: " + std::to_string(points.rows()) + " points for a " +
                           std::to_string(width) + " x " + std::to_string(height) + " cloud");
    }
    if (!viewpoint_origin.allFinite() || !viewpoint_orientation.allFinite() ||
        std::abs(viewpoint_orientation.norm() - 1.0) > 1e-6) {
        throw InvalidInput("write_raw_pcd: the viewpoint needs a finite origin and a unit quaternion");
    }
    pcl::PCLPointCloud2 blob;
    const std::uint32_t size = float32 ? 4 : 8;
    const char* names[3] = {"x", "y", "z"};
    for (int c = 0; c < 3; ++c) {
        pcl::PCLPointField f;
        f.name = names[c];
        f.offset = size * static_cast<std::uint32_t>(c);
        f.datatype = float32 ? pcl::PCLPointField::FLOAT32 : pcl::PCLPointField::FLOAT64;
        f.count = 1;
        blob.fields.push_back(f);
    }
    blob.width = width;
    blob.height = height;
    blob.point_step = 3 * size;
    blob.row_step = blob.point_step * width;
    blob.is_dense = points.allFinite();
    blob.data.resize(static_cast<std::size_t>(blob.row_step) * height);
    for (Eigen::Index i = 0; i < points.rows(); ++i) {
        std::uint8_t* dst = blob.data.data() + static_cast<std::size_t>(i) * blob.point_step;
        for (int c = 0; c < 3; ++c) {
            if (float32) {
                const float v = static_cast<float>(points(i, c));
                std::memcpy(dst + 4 * c, &v, 4);
            } else {
                const double v = points(i, c);
                std::memcpy(dst + 8 * c, &v, 8);
            }
        }
    }
    const Eigen::Vector4f origin(static_cast<float>(viewpoint_origin.x()),
                                 static_cast<float>(viewpoint_origin.y()),
                                 static_cast<float>(viewpoint_origin.z()), 0.0f);
    const Eigen::Quaternionf q(static_cast<float>(viewpoint_orientation[0]),
                               static_cast<float>(viewpoint_orientation[1]),
                               static_cast<float>(viewpoint_orientation[2]),
                               static_cast<float>(viewpoint_orientation[3]));
    pcl::PCDWriter writer;
    if (writer.writeBinary(path, blob, origin, q) < 0) throw IoError("writing '" + path + "' failed");
}

void write_point_cloud(const std::string& path, const PointCloud& cloud, bool binary) {
    const Format format = format_of(path);
    cloud.validate("write_point_cloud", /*require_normals=*/false, /*allow_empty=*/true);
    if (format == Format::kPly) {
        write_ply(path, cloud, binary);
    } else {
        write_pcd(path, cloud, binary);
    }
}

}  // namespace taskgrasp
