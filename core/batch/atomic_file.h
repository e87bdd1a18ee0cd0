#pragma once
// Writing a file so that readers see either the old content or the whole new one:
// write a temporary file beside it, fsync it, rename it over, fsync the directory.
#include <filesystem>
#include <string_view>

namespace divitor::batch {

// Precondition: path's parent directory exists. Throws Io naming the path on any failure
// (the temporary file is removed then).
void writeFileAtomically(const std::filesystem::path& path, std::string_view bytes);

}  // namespace divitor::batch
