#include "taskgrasp/core/error.hpp"
#include "taskgrasp/grasp/correlation.hpp"

namespace taskgrasp::grasp {

std::string backend_name(Backend b) { return b == Backend::Fft ? "fft" : "sparse"; }

bool every_contact_touches(const VoxelGrid& object, const GripperKernel& kernel, const Eigen::Vector3i& x) {
    for (const auto& path : kernel.contact_paths) {
        bool touched = false;
        for (const auto& o : path) {
            const Eigen::Vector3i y = x + o;
            if (object.contains(y) && object.at(y) != 0) {
                touched = true;
                break;
            }
        }
        if (!touched) return false;
    }
    return true;
}

Backend backend_from_name(const std::string& name) {
    if (name == "fft") return Backend::Fft;
    if (name == "sparse") return Backend::Sparse;
    throw UnknownName("unknown correlation backend '" + name + "' (known: fft, sparse)");
}

}  // namespace taskgrasp::grasp
