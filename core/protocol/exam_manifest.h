#pragma once
// archive/exams/<exam>/manifest.xml: the list of a finished exam's files with size and
// SHA-256, and every measurement of its measurements.xml, written last by the render daemon when it publishes an
// exam. The query endpoint serves only files this manifest names. Format:
//   <exam-manifest version="1" exam="E2026-0042">
//     <measurement name="inter-molar-width" arch="maxillary" value="45.200" unit="mm"/>
//     <measurement name="mesiodistal-width" arch="mandible" tooth="46" value="11.020" unit="mm"/>
//     <measurement name="bolton-overall" arch="both" absent="no mandible teeth" unit="%"/>
//     <file name="maxillary.stl" size="1234567" sha256="<64 hex>"/>
//     <file name="teeth/16.stl" size="..." sha256="..."/>
//     <missing output="occluded-model" stage="maxillary/marks" reason="..."/>
//   </exam-manifest>
// A <missing> per output the batch asked for that a partial exam lacks (arch="..." for
// an arch's own output): published with everything else, flagged for the lab.
// File names are relative to the exam folder ('/'-separated, see isValidArtifactName);
// manifest.xml itself is never listed.
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <pugixml.hpp>

#include "core/batch/strict_xml.h"
#include "core/protocol/messages.h"

namespace divitor::protocol {

inline constexpr const char* kExamManifestFile = "manifest.xml";
inline constexpr const char* kExamManifestVersion = "1";
inline constexpr std::size_t kMaxManifestBytes = 16 << 20;

struct ExamManifest {
  std::string exam;
  std::vector<Measurement> measurements;
  std::vector<Artifact> files;  // unique names
  std::vector<MissingOutput> missing;  // outputs a partial exam lacks, with the stage and reason
  friend bool operator==(const ExamManifest&, const ExamManifest&) = default;
};

// 1..200 bytes of '/'-separated segments; each segment 1..64 of [A-Za-z0-9._-] starting
// with a letter, digit or '_' (so no "..", no hidden files, no absolute paths, no '%' or '\').
bool isValidArtifactName(std::string_view name);
bool isValidSha256Hex(std::string_view hex);  // 64 lower-case hex digits

std::string examManifestXml(const ExamManifest& manifest);
// Throws BadInput "WHERE:LINE: ..." for malformed XML, bad names, sizes or hashes,
// duplicate names, and manifest.xml listed.
ExamManifest parseExamManifest(std::string_view xml, const std::string& where);
// Reads examDir/manifest.xml; throws Io when it cannot be read (e.g. not published yet).
ExamManifest readExamManifest(const std::filesystem::path& examDir);
// Writes examDir/manifest.xml atomically (temporary file, fsync, rename).
void writeExamManifest(const std::filesystem::path& examDir, const ExamManifest& manifest);
// The manifest of every regular file below examDir (except manifest.xml), sorted by name,
// hashing each. Throws BadInput naming a file whose name isValidArtifactName refuses.
ExamManifest scanExamFolder(const std::filesystem::path& examDir, const std::string& exam,
                            std::vector<Measurement> measurements = {});

const Artifact* findArtifact(const ExamManifest& manifest, std::string_view name);

// The <measurement> and <file> elements, shared with the manifest response.
void appendMeasurement(pugi::xml_node parent, const Measurement& m);
void appendArtifact(pugi::xml_node parent, const Artifact& a);
void appendMissing(pugi::xml_node parent, const MissingOutput& m);
MissingOutput readMissing(const batch::StrictXml& xml, pugi::xml_node node);
Measurement readMeasurement(const batch::StrictXml& xml, pugi::xml_node node);
Artifact readArtifact(const batch::StrictXml& xml, pugi::xml_node node);

}  // namespace divitor::protocol
