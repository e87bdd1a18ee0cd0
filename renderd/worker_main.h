#pragma once
// `divitor-renderd --worker BATCH --job ID`: one exam rendered in its own process, into
// a staging folder published atomically. Exit 0 on success; otherwise the reason goes
// to kWorkerResultFd and the exit code says whether retrying can help.
#include <filesystem>

#include "core/config/config.h"

namespace divitor::renderd {

int runWorker(const config::Config& config, const std::filesystem::path& batchFile, long long jobId, int threads);

}  // namespace divitor::renderd
