#pragma once
// measurements.xml and measurements.csv (README "Measurements" documents both formats):
// every value with its unit, or absent with the reason, and the landmarks it was taken
// between with their coordinates (mm, the teeth meshes' frame).
#include <filesystem>
#include <string>

#include "core/ortho/measurements.h"

namespace divitor::ortho {

std::string measurementsXml(const ExamMeasurements& exam);
std::string measurementsCsv(const ExamMeasurements& exam);

// Through a temporary file and a rename. @throws Io naming the path.
void writeMeasurementsXml(const ExamMeasurements& exam, const std::filesystem::path& path);
void writeMeasurementsCsv(const ExamMeasurements& exam, const std::filesystem::path& path);

}  // namespace divitor::ortho
