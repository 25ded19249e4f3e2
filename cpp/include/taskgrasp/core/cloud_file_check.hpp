// Checks of a point-cloud file before any parser sees it: that the path is a regular file
// (saying what it is otherwise), and that the counts its PLY or PCD header declares fit in the
// bytes that follow the header. PCL's parsers allocate what the header says, so a header
// declaring 4e9 vertices in a 100-byte file would otherwise cost gigabytes before the
// truncation is noticed.
#pragma once

#include <cstdint>
#include <string>

namespace taskgrasp {

/// Points a cloud file may hold: 2e7 points are 480 MB of float64 coordinates (twice that with
/// normals), more than a thousand lidar sweeps; a larger file is refused (ResourceLimit).
inline constexpr std::uint64_t kMaxCloudPoints = 20'000'000;

/// Bytes a PLY or PCD header may take (a header is a few hundred bytes).
inline constexpr std::size_t kMaxCloudHeaderBytes = 64 * 1024;

/// Throws IoError unless `path` is a regular file (naming a directory, FIFO, device, socket,
/// symbolic-link loop or missing file as such) that can be opened for reading; returns its size.
std::uintmax_t check_regular_file(const std::string& path, const std::string& what);

/// Throws MalformedFile when the PLY header of `path` is not one (or declares lists in the
/// vertex element, or more records than the bytes after the header can hold), ResourceLimit
/// when it declares more than kMaxCloudPoints vertices. Returns the vertex count.
std::uint64_t check_ply_header(const std::string& path);

/// The same for a PCD header (FIELDS, SIZE, TYPE, COUNT, WIDTH, HEIGHT, POINTS, DATA).
std::uint64_t check_pcd_header(const std::string& path);

}  // namespace taskgrasp
