#pragma once
// Publishing a rendered exam: the worker renders into a hidden folder beside the
// archive's exam folders and renames it into place, so a clinic never sees a
// half-made exam. A re-render swaps the new folder with the old one atomically.
#include <filesystem>
#include <string>

namespace divitor::render {

// A fresh, empty, hidden folder under examsDir for one attempt at rendering `exam`
// (".render-<exam>-<pid>-<n>"): never served, since exam codes cannot start with '.'.
std::filesystem::path makeStagingFolder(const std::filesystem::path& examsDir, const std::string& exam);

// Moves staging to examsDir/<exam>: rename when absent, else an atomic exchange
// (renameat2 RENAME_EXCHANGE) followed by removal of the old version; fsyncs examsDir.
void publishExam(const std::filesystem::path& staging, const std::filesystem::path& examsDir, const std::string& exam);

// Removes staging folders left by workers that died (at daemon start). Returns how many.
int removeStagingLeftovers(const std::filesystem::path& examsDir);

}  // namespace divitor::render
