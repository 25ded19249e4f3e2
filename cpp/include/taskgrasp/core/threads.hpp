// How many threads a parallel loop uses.
#pragma once

namespace taskgrasp {

/// `requested` when > 0; otherwise the TASKGRASP_THREADS environment variable when set to a
/// positive integer; otherwise the number of hardware threads. Throws InvalidInput when
/// `requested` < 0 or TASKGRASP_THREADS is set but not a positive integer.
int resolve_threads(int requested);

}  // namespace taskgrasp
