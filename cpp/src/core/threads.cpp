#include "taskgrasp/core/threads.hpp"

#include <cstdlib>
#include <string>
#include <thread>

#include "taskgrasp/core/error.hpp"

namespace taskgrasp {

int resolve_threads(int requested) {
    if (requested < 0) {
        throw InvalidInput("threads = " + std::to_string(requested) +
                           "; use 0 for the default or a positive count");
    }
    if (requested > 0) return requested;
    if (const char* env = std::getenv("TASKGRASP_THREADS"); env != nullptr && *env != '\0') {
        char* end = nullptr;
        const long value = std::strtol(env, &end, 10);
        if (end == env || *end != '\0' || value <= 0 || value > 4096) {
            throw InvalidInput(std::string("TASKGRASP_THREADS='") + env +
                               "' is not a positive integer");
        }
        return static_cast<int>(value);
    }
    const unsigned hw = std::thread::hardware_concurrency();
    return hw > 0 ? static_cast<int>(hw) : 1;
}

}  // namespace taskgrasp
