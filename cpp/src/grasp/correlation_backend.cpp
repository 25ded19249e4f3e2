#include "taskgrasp/core/error.hpp"
#include "taskgrasp/grasp/correlation.hpp"

namespace taskgrasp::grasp {

std::string backend_name(Backend b) { return b == Backend::Fft ? "fft" : "sparse"; }

Backend backend_from_name(const std::string& name) {
    if (name == "fft") return Backend::Fft;
    if (name == "sparse") return Backend::Sparse;
    throw UnknownName("unknown correlation backend '" + name + "' (known: fft, sparse)");
}

}  // namespace taskgrasp::grasp
