#pragma once
// The one config file shared by divitor-scp and divitor-renderd (config/divitor.xml,
// schema config/divitor.xsd). Every key has a default that works for a demo; unknown
// elements or attributes and out-of-range values are errors naming FILE:LINE.
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "core/config/arch_rules.h"
#include "core/config/schedule.h"

namespace divitor::config {

enum class IndexKind { Sqlite, Postgresql };  // index="sqlite" | "postgresql"

struct ArchiveConfig {
  // <archive root="archive" sync="normal"/>: a relative root is relative to the config file's folder.
  std::filesystem::path root;  // always absolute after loading
  bool fullSync = false;       // sync="full": SQLite fsyncs every commit (files are always fsynced)
  // index="postgresql" connection="postgresql:///divitor?host=/run/postgresql"
  // password-file="FILE": the index on a PostgreSQL database shared by several nodes
  // (root then a folder they share); connection and password-file only with postgresql.
  IndexKind index = IndexKind::Sqlite;
  std::string connection{};            // a libpq connection string or URI
  std::filesystem::path passwordFile{};  // empty: libpq's PGPASSWORD / ~/.pgpass
  // min-free: the disk floor; below it new C-STOREs are refused (A700) and renderd starts
  // no job, until space is back. 0: no floor.
  std::uint64_t minFree = 1ull << 30;
  std::filesystem::path incomingDir() const { return root / "incoming"; }
  std::filesystem::path dicomDir() const { return root / "dicom"; }
  std::filesystem::path examsDir() const { return root / "exams"; }
  std::filesystem::path spoolPendingDir() const { return root / "spool" / "pending"; }
  std::filesystem::path indexPath() const { return root / "index.sqlite"; }
  friend bool operator==(const ArchiveConfig&, const ArchiveConfig&) = default;
};

enum class DuplicatePolicy { Reject, KeepNewer };  // "reject" | "keep-newer"

// <allow calling-aet="CT01" host="10.0.0.5"/>: an association must match one entry
// (both given attributes); no entries: any calling AE from any host.
struct AllowEntry {
  std::string callingAet;  // empty: any
  std::string host;        // numeric IPv4/IPv6 address; empty: any
  friend bool operator==(const AllowEntry&, const AllowEntry&) = default;
};

struct ScpConfig {
  std::string aet = "DIVITOR";  // 1..16 chars, no backslash or control characters
  std::string bind = "127.0.0.1";
  int port = 11112;             // 1..65535
  int maxAssociations = 16;     // 1..256; beyond: transient rejection
  std::chrono::seconds stable{30};               // stable-seconds, 1..86400
  DuplicatePolicy duplicatePolicy = DuplicatePolicy::Reject;
  std::chrono::seconds networkTimeout{30};       // network-timeout: ACSE/DIMSE timeout, 1s..1h
  std::chrono::seconds stopTimeout{10};          // stop-timeout: in-flight associations' bound at SIGTERM
  std::chrono::seconds artimTimeout{10};         // artim-timeout: a connection's wait for its A-ASSOCIATE-RQ, 1s..1h
  std::chrono::seconds idleTimeout{30};          // idle-timeout: an association's wait for its next command, 1s..1h
  int maxConnectionsPerHost = 8;                 // max-connections-per-host: 1..256; beyond, a transient rejection
  // DICOM TLS (DCMTK dcmtls) on its own port: tls-port (0: off) with tls-cert + tls-key
  // (PEM, relative to the config folder); tls-ca set: a client certificate signed by it is required.
  int tlsPort = 0;
  std::filesystem::path tlsCert, tlsKey, tlsCa;
  std::uint32_t maxPdu = 116794;                 // max-pdu: 4096..131072 (DCMTK's range)
  // A received dataset's bounds, checked before it is parsed (ingest::DatasetLimits).
  int maxDatasetDepth = 64;                      // max-dataset-depth: sequence nesting, 1..10000
  std::uint64_t maxDatasetElements = 500000;     // max-dataset-elements: 100..100000000
  std::uint64_t maxElementLength = 1ull << 30;   // max-element-length bytes: 1 KiB..4294967294
  std::uint64_t maxInflatedSize = 256ull << 20;  // max-inflated-size: a deflated dataset inflated, 1 MiB..16 GiB
  std::vector<AllowEntry> allow;
  // <trusted-resender calling-aet="..."/>: senders whose series may join an exam of another study.
  std::vector<std::string> trustedResenders;
  // <sop-classes><sop-class uid="..."/></sop-classes>; defaults: defaultSopClasses().
  std::vector<std::string> sopClasses;
  friend bool operator==(const ScpConfig&, const ScpConfig&) = default;
};

// CT Image, Enhanced CT, Legacy Converted Enhanced CT, Secondary Capture (single and
// multi-frame), Grayscale Softcopy Presentation State, X-Ray Radiation Dose SR,
// Encapsulated PDF, Raw Data.
std::vector<std::string> defaultSopClasses();

struct QueryConfig {
  bool enabled = true;
  std::string bind = "127.0.0.1";
  int port = 8080;
  std::filesystem::path tlsCert, tlsKey;  // both or neither; relative to the config folder; set: HTTPS
  int threads = 2;                        // 1..64
  std::uint64_t maxBody = 1 << 20;        // max-body bytes, 1 KiB..64 MiB
  int maxHeaders = 64;                    // 1..1000
  std::uint32_t maxHeaderBytes = 16384;   // max-header-bytes (all header lines together), 1 KiB..1 MiB
  std::chrono::seconds requestTimeout{10};  // request-timeout: whole request read, 1s..10m
  int maxConnections = 256;               // 1..100000; beyond, 503 (then, 64 more on, dropped)
  int maxConnectionsPerHost = 32;         // max-connections-per-host: 1..100000; beyond, 503
  int maxPendingHeaders = 64;             // max-pending-headers: connections still sending a header, 1..100000
  int pageSize = 100;                     // page-size: default page size, 1..maxPageSize
  int maxPageSize = 1000;                 // max-page-size: 1..100000
  std::filesystem::path web;              // the built viewer (docs/viewer.md); relative to the config folder; empty: none
  // allow-plain-http: a non-loopback bind without TLS is refused at load unless true
  // (API keys and patient data would cross the network in clear).
  bool allowPlainHttp = false;
  bool tls() const { return !tlsCert.empty(); }
  friend bool operator==(const QueryConfig&, const QueryConfig&) = default;
};

struct RenderdConfig {
  int workers = 0;                         // "auto" = number of cores (resolved at load); 1..256
  int threadsPerWorker = 0;                // threads-per-worker: "auto" (0) = cores / workers; 1..64
  Schedule window;                         // default "always"
  std::chrono::seconds jobTimeout{3600};   // job-timeout, 1s..7d
  int retries = 2;                         // 0..100 retries after the first attempt
  std::chrono::seconds retryBackoff{60};   // retry-backoff: first retry delay, doubled each time
  std::uint64_t memoryLimit = 4ull << 30;  // memory-limit bytes per worker, >= 64 MiB
  std::chrono::seconds lease{60};          // lease: job lease, renewed while running, 5s..1h
  std::chrono::seconds poll{5};            // poll: spool/index scan interval, 1s..1h
  // stop-timeout: at SIGTERM, how long running jobs may go on to finish (and publish) before
  // they are stopped and re-queued; 0s..1h. Under the unit's TimeoutStopSec=30.
  std::chrono::seconds stopTimeout{20};
  std::chrono::seconds surfaceCache{30 * 86400};  // surface-cache: how long an exam's surfaces are kept for re-renders; 0s: off
  friend bool operator==(const RenderdConfig&, const RenderdConfig&) = default;
};

struct LogConfig {
  std::string level = "info";     // trace | debug | info | warn | error | critical | off
  std::filesystem::path file;     // empty: console only; relative to the config folder; "{program}" → the daemon's name
  std::uint64_t maxFileSize = 64ull << 20;  // max-file-size: rotate beyond it, 64 KiB..64 GiB
  int maxFiles = 5;               // max-files: the file and its rotated copies kept, 1..1000
  friend bool operator==(const LogConfig&, const LogConfig&) = default;
};

struct Config {
  std::filesystem::path file;  // the file it came from (empty for defaults)
  ArchiveConfig archive;
  ScpConfig scp;
  std::vector<ArchRule> archRules = defaultArchRules();  // <arch-rules> replaces them wholly
  QueryConfig query;
  RenderdConfig renderd;
  LogConfig log;
  friend bool operator==(const Config&, const Config&) = default;
};

// 127.0.0.0/8 or ::1: a listener there is reachable from this machine only.
bool isLoopbackAddress(const std::string& address);

// Every default; relative paths (archive root "archive") resolved against baseDir.
Config defaultConfig(const std::filesystem::path& baseDir);

// Throws BadInput "FILE:LINE: <scp port=...>: ..." for malformed XML, DTDs/entities,
// unknown elements/attributes, wrong types or ranges; Io when the file cannot be read.
Config loadConfig(const std::filesystem::path& file);
// The same from memory; where names the source in errors, baseDir resolves relative paths.
Config parseConfig(std::string_view xml, const std::string& where, const std::filesystem::path& baseDir);

}  // namespace divitor::config
