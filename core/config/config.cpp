#include "core/config/config.h"

#include <arpa/inet.h>

#include <algorithm>
#include <fstream>
#include <thread>

#include "core/batch/strict_xml.h"
#include "core/config/duration.h"
#include "core/error/error.h"
#include "core/vocabulary/uid.h"

namespace divitor::config {

namespace {

using batch::StrictXml;
using std::chrono::seconds;

constexpr std::size_t kMaxConfigBytes = 1 << 20;

std::filesystem::path resolve(const std::filesystem::path& baseDir, const std::string& path) {
  const std::filesystem::path p(path);
  return (p.is_absolute() ? p : baseDir / p).lexically_normal();
}

bool isIpv4Address(const std::string& text) {
  unsigned char buf[16];
  return ::inet_pton(AF_INET, text.c_str(), buf) == 1;
}

bool isNumericAddress(const std::string& text) {
  unsigned char buf[16];
  return isIpv4Address(text) || ::inet_pton(AF_INET6, text.c_str(), buf) == 1;
}

}  // namespace

bool isLoopbackAddress(const std::string& address) {
  unsigned char buf[16] = {};
  if (::inet_pton(AF_INET, address.c_str(), buf) == 1) return buf[0] == 127;
  if (::inet_pton(AF_INET6, address.c_str(), buf) == 1) {
    static const unsigned char loopback[16] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1};
    return std::equal(buf, buf + 16, loopback);
  }
  return false;
}

namespace {

bool isAeTitle(const std::string& aet) {
  if (aet.empty() || aet.size() > 16) return false;
  if (std::all_of(aet.begin(), aet.end(), [](char c) { return c == ' '; })) return false;
  return std::all_of(aet.begin(), aet.end(), [](char c) { return c >= 0x20 && c < 0x7f && c != '\\'; });
}

// Readers of one attribute each: they keep the default when the attribute is absent.
class Reader {
 public:
  Reader(const StrictXml& xml, std::filesystem::path baseDir) : x_(xml), baseDir_(std::move(baseDir)) {}
  const StrictXml& xml() const { return x_; }

  void integer(pugi::xml_node n, const char* name, int& out, int min, int max) const {
    if (auto v = x_.integer(n, name, min, max)) out = static_cast<int>(*v);
  }
  void text(pugi::xml_node n, const char* name, std::string& out) const {
    if (auto v = x_.text(n, name)) out = *v;
  }
  // ipv4Only: DCMTK 3.6.7 accepts IPv4 connections only, so the SCP's listen address is IPv4.
  void address(pugi::xml_node n, const char* name, std::string& out, bool ipv4Only = false) const {
    auto v = x_.text(n, name);
    if (!v) return;
    if (ipv4Only && !isIpv4Address(*v))
      x_.failAttribute(n, name, "not a numeric IPv4 address (the SCP listens on IPv4 only)");
    if (!isNumericAddress(*v)) x_.failAttribute(n, name, "not a numeric IPv4 or IPv6 address");
    out = *v;
  }
  void path(pugi::xml_node n, const char* name, std::filesystem::path& out) const {
    auto v = x_.text(n, name);
    if (!v) return;
    if (v->empty()) x_.failAttribute(n, name, "must not be empty");
    out = resolve(baseDir_, *v);
  }
  // Durations in whole seconds within [min, max].
  void duration(pugi::xml_node n, const char* name, seconds& out, seconds min, seconds max) const {
    auto v = x_.text(n, name);
    if (!v) return;
    const auto ms = parseDuration(*v);
    if (!ms) x_.failAttribute(n, name, "not a duration (e.g. 30s, 90m, 1h, 2d)");
    if (ms->count() % 1000 != 0) x_.failAttribute(n, name, "must be whole seconds");
    const seconds s = std::chrono::duration_cast<seconds>(*ms);
    if (s < min || s > max)
      x_.failAttribute(n, name, "out of range " + std::to_string(min.count()) + "s.." + std::to_string(max.count()) + "s");
    out = s;
  }
  template <typename T>
  void size(pugi::xml_node n, const char* name, T& out, std::uint64_t min, std::uint64_t max) const {
    auto v = x_.text(n, name);
    if (!v) return;
    const auto bytes = parseByteSize(*v);
    if (!bytes) x_.failAttribute(n, name, "not a size (e.g. 65536, 64KiB, 512MiB, 4GiB)");
    if (*bytes < min || *bytes > max)
      x_.failAttribute(n, name, "out of range " + std::to_string(min) + ".." + std::to_string(max) + " bytes");
    out = static_cast<T>(*bytes);
  }
  void flag(pugi::xml_node n, const char* name, bool& out) const {
    if (auto v = x_.boolean(n, name)) out = *v;
  }

 private:
  const StrictXml& x_;
  std::filesystem::path baseDir_;
};

void readArchive(const Reader& r, pugi::xml_node n, ArchiveConfig& a) {
  r.xml().allowOnly(n, {"root", "sync", "min-free", "index", "connection", "password-file"});
  r.path(n, "root", a.root);
  r.size(n, "min-free", a.minFree, 0, 1ull << 50);
  const std::string sync = r.xml().text(n, "sync").value_or("normal");
  if (sync != "normal" && sync != "full") r.xml().failAttribute(n, "sync", "expected normal or full");
  a.fullSync = sync == "full";
  const std::string index = r.xml().text(n, "index").value_or("sqlite");
  if (index != "sqlite" && index != "postgresql") r.xml().failAttribute(n, "index", "expected sqlite or postgresql");
  a.index = index == "postgresql" ? IndexKind::Postgresql : IndexKind::Sqlite;
  r.text(n, "connection", a.connection);
  r.path(n, "password-file", a.passwordFile);
  if (a.index == IndexKind::Postgresql && a.connection.empty())
    r.xml().failAttribute(n, "index", "index=\"postgresql\" needs a connection attribute");
  if (a.index == IndexKind::Sqlite && n.attribute("connection"))
    r.xml().failAttribute(n, "connection", "only with index=\"postgresql\"");
  if (a.index == IndexKind::Sqlite && n.attribute("password-file"))
    r.xml().failAttribute(n, "password-file", "only with index=\"postgresql\"");
}

void readScp(const Reader& r, pugi::xml_node n, ScpConfig& s) {
  const StrictXml& x = r.xml();
  x.allowOnly(n,
              {"aet", "bind", "port", "max-associations", "stable-seconds", "duplicate-policy", "network-timeout",
               "stop-timeout", "max-pdu", "max-dataset-depth", "max-dataset-elements", "max-element-length", "max-inflated-size", "artim-timeout",
               "idle-timeout", "max-connections-per-host", "tls-port", "tls-cert", "tls-key", "tls-ca"},
              {"allow", "trusted-resender", "sop-classes"});
  r.text(n, "aet", s.aet);
  if (!isAeTitle(s.aet)) x.failAttribute(n, "aet", "an AE title is 1..16 printable characters without backslash");
  r.address(n, "bind", s.bind, /*ipv4Only=*/true);
  r.integer(n, "port", s.port, 1, 65535);
  r.integer(n, "max-associations", s.maxAssociations, 1, 256);
  r.duration(n, "stable-seconds", s.stable, seconds(1), seconds(86400));
  if (auto policy = x.text(n, "duplicate-policy")) {
    if (*policy == "reject") s.duplicatePolicy = DuplicatePolicy::Reject;
    else if (*policy == "keep-newer") s.duplicatePolicy = DuplicatePolicy::KeepNewer;
    else x.failAttribute(n, "duplicate-policy", "expected reject or keep-newer");
  }
  r.duration(n, "network-timeout", s.networkTimeout, seconds(1), seconds(3600));
  r.duration(n, "stop-timeout", s.stopTimeout, seconds(0), seconds(3600));
  r.size(n, "max-pdu", s.maxPdu, 4096, 131072);
  r.duration(n, "artim-timeout", s.artimTimeout, seconds(1), seconds(3600));
  r.duration(n, "idle-timeout", s.idleTimeout, seconds(1), seconds(3600));
  r.integer(n, "max-connections-per-host", s.maxConnectionsPerHost, 1, 256);
  r.integer(n, "tls-port", s.tlsPort, 0, 65535);
  r.path(n, "tls-cert", s.tlsCert);
  r.path(n, "tls-key", s.tlsKey);
  r.path(n, "tls-ca", s.tlsCa);
  if (s.tlsCert.empty() != s.tlsKey.empty()) x.fail(n, "tls-cert and tls-key go together");
  if ((s.tlsPort != 0) != !s.tlsCert.empty()) x.fail(n, "tls-port and tls-cert/tls-key go together");
  if (!s.tlsCa.empty() && s.tlsPort == 0) x.failAttribute(n, "tls-ca", "needs tls-port");
  if (s.tlsPort != 0 && s.tlsPort == s.port) x.failAttribute(n, "tls-port", "must differ from port");
  r.integer(n, "max-dataset-depth", s.maxDatasetDepth, 1, 10000);
  if (auto v = x.integer(n, "max-dataset-elements", 100, 100000000)) s.maxDatasetElements = static_cast<std::uint64_t>(*v);
  r.size(n, "max-element-length", s.maxElementLength, 1024, 0xFFFFFFFEull);
  r.size(n, "max-inflated-size", s.maxInflatedSize, 1ull << 20, 16ull << 30);
  for (pugi::xml_node allow : n.children("allow")) {
    x.allowOnly(allow, {"calling-aet", "host"});
    AllowEntry entry;
    r.text(allow, "calling-aet", entry.callingAet);
    r.address(allow, "host", entry.host);
    if (!allow.attribute("calling-aet") && !allow.attribute("host")) x.fail(allow, "needs calling-aet or host");
    if (allow.attribute("calling-aet") && !isAeTitle(entry.callingAet))
      x.failAttribute(allow, "calling-aet", "an AE title is 1..16 printable characters without backslash");
    s.allow.push_back(entry);
  }
  for (pugi::xml_node trusted : n.children("trusted-resender")) {
    x.allowOnly(trusted, {"calling-aet"});
    const std::string aet = x.requiredText(trusted, "calling-aet");
    if (!isAeTitle(aet)) x.failAttribute(trusted, "calling-aet", "an AE title is 1..16 printable characters without backslash");
    s.trustedResenders.push_back(aet);
  }
  if (pugi::xml_node classes = x.optionalChild(n, "sop-classes")) {
    x.allowOnly(classes, {}, {"sop-class"});
    s.sopClasses.clear();
    for (pugi::xml_node c : classes.children("sop-class")) {
      x.allowOnly(c, {"uid"});
      const std::string uid = x.requiredText(c, "uid");
      if (!vocabulary::isValidUid(uid)) x.failAttribute(c, "uid", "not a DICOM UID");
      if (std::find(s.sopClasses.begin(), s.sopClasses.end(), uid) != s.sopClasses.end())
        x.failAttribute(c, "uid", "given twice");
      s.sopClasses.push_back(uid);
    }
    if (s.sopClasses.empty()) x.fail(classes, "no <sop-class>: nothing could be stored");
  }
}

ArchField fieldFromName(const StrictXml& x, pugi::xml_node n) {
  const std::string name = x.text(n, "field").value_or("any");
  for (ArchField f : {ArchField::Any, ArchField::SeriesDescription, ArchField::ProtocolName, ArchField::BodyPartExamined})
    if (name == archFieldName(f)) return f;
  x.failAttribute(n, "field", "expected any, series-description, protocol-name or body-part");
}

void readArchRules(const StrictXml& x, pugi::xml_node n, std::vector<ArchRule>& rules) {
  x.allowOnly(n, {}, {"rule"});
  rules.clear();
  for (pugi::xml_node rule : n.children("rule")) {
    x.allowOnly(rule, {"field", "contains", "regex", "arch"});
    ArchRule r;
    r.field = fieldFromName(x, rule);
    const bool hasContains = rule.attribute("contains"), hasRegex = rule.attribute("regex");
    if (hasContains == hasRegex) x.fail(rule, "needs exactly one of contains or regex");
    r.isRegex = hasRegex;
    const char* attribute = hasRegex ? "regex" : "contains";
    r.pattern = x.requiredText(rule, attribute);
    if (r.pattern.size() > 256) x.failAttribute(rule, attribute, "longer than 256 characters");
    if (r.isRegex) {
      if (auto error = archRegexError(r.pattern))
        x.failAttribute(rule, "regex", "not a valid regular expression: " + *error);
    }
    const auto arch = batch::archFromName(x.requiredText(rule, "arch"));
    if (!arch) x.failAttribute(rule, "arch", "expected maxillary, mandible or both");
    r.arch = *arch;
    rules.push_back(r);
  }
}

void readQuery(const Reader& r, pugi::xml_node n, QueryConfig& q) {
  const StrictXml& x = r.xml();
  x.allowOnly(n, {"enabled", "bind", "port", "tls-cert", "tls-key", "threads", "max-body", "max-headers",
                  "max-header-bytes", "request-timeout", "max-connections", "max-connections-per-host",
                  "max-pending-headers", "page-size", "max-page-size", "web", "allow-plain-http"});
  r.flag(n, "enabled", q.enabled);
  r.address(n, "bind", q.bind);
  r.integer(n, "port", q.port, 1, 65535);
  r.path(n, "tls-cert", q.tlsCert);
  r.path(n, "tls-key", q.tlsKey);
  if (q.tlsCert.empty() != q.tlsKey.empty()) x.fail(n, "tls-cert and tls-key go together");
  r.integer(n, "threads", q.threads, 1, 64);
  r.size(n, "max-body", q.maxBody, 1024, 64ull << 20);
  r.integer(n, "max-headers", q.maxHeaders, 1, 1000);
  r.size(n, "max-header-bytes", q.maxHeaderBytes, 1024, 1u << 20);
  r.duration(n, "request-timeout", q.requestTimeout, seconds(1), seconds(600));
  r.integer(n, "max-connections", q.maxConnections, 1, 100000);
  r.integer(n, "max-connections-per-host", q.maxConnectionsPerHost, 1, 100000);
  r.integer(n, "max-pending-headers", q.maxPendingHeaders, 1, 100000);
  r.integer(n, "max-page-size", q.maxPageSize, 1, 100000);
  r.integer(n, "page-size", q.pageSize, 1, 100000);
  if (q.pageSize > q.maxPageSize) x.failAttribute(n, "page-size", "larger than max-page-size");
  r.path(n, "web", q.web);
  r.flag(n, "allow-plain-http", q.allowPlainHttp);
  if (q.enabled && !q.tls() && !isLoopbackAddress(q.bind) && !q.allowPlainHttp)
    x.failAttribute(n, "bind", "not a loopback address and no tls-cert/tls-key: API keys and patient data would cross "
                               "the network in clear (give TLS, or allow-plain-http=\"true\" behind a TLS proxy)");
}

void readRenderd(const Reader& r, pugi::xml_node n, RenderdConfig& d) {
  const StrictXml& x = r.xml();
  x.allowOnly(n, {"workers", "threads-per-worker", "window", "job-timeout", "retries", "retry-backoff", "memory-limit", "lease",
                  "poll", "surface-cache", "stop-timeout"});
  if (auto workers = x.text(n, "workers"); workers && *workers != "auto") r.integer(n, "workers", d.workers, 1, 256);
  if (auto threads = x.text(n, "threads-per-worker"); threads && *threads != "auto")
    r.integer(n, "threads-per-worker", d.threadsPerWorker, 1, 64);
  if (auto window = x.text(n, "window")) {
    auto schedule = parseSchedule(*window);
    if (!schedule) x.failAttribute(n, "window", "expected always or HH:MM-HH:MM[,HH:MM-HH:MM...] (local time)");
    d.window = *schedule;
  }
  r.duration(n, "job-timeout", d.jobTimeout, seconds(1), seconds(7 * 86400));
  r.integer(n, "retries", d.retries, 0, 100);
  r.duration(n, "retry-backoff", d.retryBackoff, seconds(0), seconds(86400));
  r.size(n, "memory-limit", d.memoryLimit, 64ull << 20, 1ull << 50);
  r.duration(n, "lease", d.lease, seconds(5), seconds(3600));
  r.duration(n, "poll", d.poll, seconds(1), seconds(3600));
  r.duration(n, "surface-cache", d.surfaceCache, seconds(0), seconds(366 * 86400));
  r.duration(n, "stop-timeout", d.stopTimeout, seconds(0), seconds(3600));
}

void readLog(const Reader& r, pugi::xml_node n, LogConfig& l) {
  const StrictXml& x = r.xml();
  x.allowOnly(n, {"level", "file", "max-file-size", "max-files"});
  r.text(n, "level", l.level);
  static const char* levels[] = {"trace", "debug", "info", "warn", "error", "critical", "off"};
  if (std::none_of(std::begin(levels), std::end(levels), [&](const char* v) { return l.level == v; }))
    x.failAttribute(n, "level", "expected trace, debug, info, warn, error, critical or off");
  r.path(n, "file", l.file);
  r.size(n, "max-file-size", l.maxFileSize, 64ull << 10, 64ull << 30);
  r.integer(n, "max-files", l.maxFiles, 1, 1000);
}

int coreCount() { return std::max(1, static_cast<int>(std::thread::hardware_concurrency())); }

}  // namespace

std::vector<std::string> defaultSopClasses() {
  return {
      "1.2.840.10008.5.1.4.1.1.2",      // CT Image Storage
      "1.2.840.10008.5.1.4.1.1.2.1",    // Enhanced CT Image Storage
      "1.2.840.10008.5.1.4.1.1.2.2",    // Legacy Converted Enhanced CT Image Storage
      "1.2.840.10008.5.1.4.1.1.7",      // Secondary Capture Image Storage
      "1.2.840.10008.5.1.4.1.1.7.2",    // Multi-frame Grayscale Byte Secondary Capture
      "1.2.840.10008.5.1.4.1.1.7.3",    // Multi-frame Grayscale Word Secondary Capture
      "1.2.840.10008.5.1.4.1.11.1",     // Grayscale Softcopy Presentation State
      "1.2.840.10008.5.1.4.1.1.88.67",  // X-Ray Radiation Dose SR
      "1.2.840.10008.5.1.4.1.1.104.1",  // Encapsulated PDF
      "1.2.840.10008.5.1.4.1.1.66",     // Raw Data
  };
}

Config defaultConfig(const std::filesystem::path& baseDir) {
  Config c;
  const std::filesystem::path base = std::filesystem::absolute(baseDir);
  c.archive.root = resolve(base, "archive");
  c.scp.sopClasses = defaultSopClasses();
  c.renderd.workers = coreCount();
  return c;
}

Config parseConfig(std::string_view xml, const std::string& where, const std::filesystem::path& baseDir) {
  const StrictXml x(xml, where, "divitor", {kMaxConfigBytes, 8});
  const std::filesystem::path base = std::filesystem::absolute(baseDir);
  const Reader r(x, base);
  Config c = defaultConfig(base);
  const pugi::xml_node root = x.root();
  x.allowOnly(root, {}, {"archive", "scp", "arch-rules", "query", "renderd", "log"});
  if (pugi::xml_node n = x.optionalChild(root, "archive")) readArchive(r, n, c.archive);
  if (pugi::xml_node n = x.optionalChild(root, "scp")) readScp(r, n, c.scp);
  if (pugi::xml_node n = x.optionalChild(root, "arch-rules")) readArchRules(x, n, c.archRules);
  if (pugi::xml_node n = x.optionalChild(root, "query")) readQuery(r, n, c.query);
  if (pugi::xml_node n = x.optionalChild(root, "renderd")) readRenderd(r, n, c.renderd);
  if (pugi::xml_node n = x.optionalChild(root, "log")) readLog(r, n, c.log);
  return c;
}

Config loadConfig(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throwIo(file.string(), "cannot open the config file");
  std::string bytes(kMaxConfigBytes + 1, '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (in.bad()) throwIo(file.string(), "read failed");
  bytes.resize(static_cast<std::size_t>(in.gcount()));
  const std::filesystem::path absolute = std::filesystem::absolute(file);
  Config c = parseConfig(bytes, file.string(), absolute.parent_path());
  c.file = absolute;
  return c;
}

}  // namespace divitor::config
