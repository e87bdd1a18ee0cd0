#pragma once
// A call on a thread of its own whose stack is as large as asked: DCMTK's dataset parser
// recurses once per sequence level, so its stack need grows with the nesting allowed
// (DatasetLimits::maxDepth), beyond what the calling thread may have.
#include <cstddef>
#include <functional>

namespace divitor::ingest {

// Runs fn on a new thread with a stack of at least stackBytes and waits for it; rethrows
// what fn threw. Throws Internal when the thread cannot be created.
void callOnStack(std::size_t stackBytes, const std::function<void()>& fn);

}  // namespace divitor::ingest
