// The header checks of PLY / PCD files run before PCL's parsers: a header whose counts the file
// cannot hold is refused without allocating what it declares; special files are named.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "taskgrasp/core/cloud_file_check.hpp"
#include "taskgrasp/core/error.hpp"
#include "taskgrasp/core/point_cloud_io.hpp"

using namespace taskgrasp;

namespace {

std::string write_file(const std::string& name, const std::string& content) {
    const std::string path = (std::filesystem::temp_directory_path() / ("taskgrasp_check_" + name)).string();
    std::ofstream os(path, std::ios::binary);
    os << content;
    return path;
}

std::string ply(const std::string& count, const std::string& format = "binary_little_endian") {
    return "ply\nformat " + format + " 1.0\nelement vertex " + count +
           "\nproperty double x\nproperty double y\nproperty double z\nend_header\n";
}

}  // namespace

TEST(CloudFileCheck, PlyCountBeyondTheFileIsMalformed) {
    // 1000 records of 24 bytes need 24000 bytes; 100 follow.
    const auto path = write_file("short.ply", ply("1000") + std::string(100, '\0'));
    EXPECT_THROW(check_ply_header(path), MalformedFile);
    EXPECT_THROW(read_point_cloud(path), MalformedFile);
    // Exactly enough bytes: accepted, and the count is returned.
    const auto ok = write_file("exact.ply", ply("4") + std::string(96, '\0'));
    EXPECT_EQ(check_ply_header(ok), 4u);
    EXPECT_EQ(read_point_cloud(ok).size(), 4u);
}

TEST(CloudFileCheck, PlyHugeOrNegativeCountsAreRefusedBeforeAllocating) {
    EXPECT_THROW(check_ply_header(write_file("huge.ply", ply("4000000000") + std::string(48, '\0'))),
                 ResourceLimit);
    EXPECT_THROW(check_ply_header(write_file("neg.ply", ply("-5") + std::string(48, '\0'))), MalformedFile);
    // ASCII: at least two bytes a value.
    EXPECT_THROW(check_ply_header(write_file("ascii.ply", ply("300", "ascii") + "0 0 0\n")), MalformedFile);
}

TEST(CloudFileCheck, PlyVertexListsAndUnknownTypesAreMalformed) {
    EXPECT_THROW(check_ply_header(write_file(
                     "list.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 1\n"
                                 "property list uint32 double x\nend_header\n\xff\xff\xff\xff")),
                 MalformedFile);
    EXPECT_THROW(check_ply_header(write_file(
                     "type.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty quux x\nend_header\n1\n")),
                 MalformedFile);
}

TEST(CloudFileCheck, MessagesQuoteFileBytesAsPrintableAscii) {
    const auto path = write_file("bytes.ply", "ply\nformat ascii\xa4" "1.0\nend_header\n");
    try {
        check_ply_header(path);
        FAIL() << "accepted a bad format line";
    } catch (const MalformedFile& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("\\xa4"), std::string::npos) << what;
        for (const char c : what) EXPECT_LT(static_cast<unsigned char>(c), 0x80) << what;
    }
}

TEST(CloudFileCheck, PcdCountsMustMatchAndFit) {
    const std::string head = "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 8 8 8\nTYPE F F F\nCOUNT 1 1 1\n";
    const auto tail = [](const std::string& w, const std::string& points) {
        return "WIDTH " + w + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + points + "\nDATA binary\n";
    };
    EXPECT_THROW(check_pcd_header(write_file("mismatch.pcd", head + tail("1000", "10") +
                                                                 std::string(240, '\0'))),
                 MalformedFile);
    EXPECT_THROW(check_pcd_header(write_file("short.pcd", head + tail("1000", "1000") + std::string(100, '\0'))),
                 MalformedFile);
    EXPECT_THROW(check_pcd_header(write_file("huge.pcd", head + tail("4000000000", "4000000000"))), ResourceLimit);
    EXPECT_EQ(check_pcd_header(write_file("ok.pcd", head + tail("2", "2") + std::string(48, '\0'))), 2u);
}

TEST(CloudFileCheck, SpecialFilesAreNamedAsWhatTheyAre) {
    const auto dir = std::filesystem::temp_directory_path() / "taskgrasp_check_dir.ply";
    std::filesystem::create_directories(dir);
    try {
        check_regular_file(dir.string(), "point cloud file");
        FAIL() << "accepted a directory";
    } catch (const IoError& e) {
        EXPECT_NE(std::string(e.what()).find("a directory"), std::string::npos) << e.what();
    }
    const auto fifo = (std::filesystem::temp_directory_path() / "taskgrasp_check_fifo.ply").string();
    std::remove(fifo.c_str());
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    try {
        read_point_cloud(fifo);  // must not block on the FIFO
        FAIL() << "accepted a FIFO";
    } catch (const IoError& e) {
        EXPECT_NE(std::string(e.what()).find("FIFO"), std::string::npos) << e.what();
    }
    std::remove(fifo.c_str());
    const auto a = (std::filesystem::temp_directory_path() / "taskgrasp_check_loop_a.ply").string();
    const auto b = (std::filesystem::temp_directory_path() / "taskgrasp_check_loop_b.ply").string();
    std::remove(a.c_str());
    std::remove(b.c_str());
    std::filesystem::create_symlink(b, a);
    std::filesystem::create_symlink(a, b);
    try {
        read_point_cloud(a);
        FAIL() << "accepted a symbolic-link loop";
    } catch (const IoError& e) {
        EXPECT_NE(std::string(e.what()).find("loop"), std::string::npos) << e.what();
    }
    std::remove(a.c_str());
    std::remove(b.c_str());
}
