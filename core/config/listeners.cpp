#include "core/config/listeners.h"

namespace divitor::config {

namespace {

std::string hostPort(const std::string& bind, int port) {
  return (bind.find(':') != std::string::npos ? "[" + bind + "]" : bind) + ":" + std::to_string(port);
}

}  // namespace

std::vector<ListenerNote> describeListeners(const Config& cfg) {
  std::vector<ListenerNote> notes;
  const bool dicomLoopback = isLoopbackAddress(cfg.scp.bind);
  const std::string scannerWarning =
      dicomLoopback ? "loopback only: a scanner on another machine cannot reach it (set <scp bind> to this host's address)"
                    : "";
  notes.push_back({"DICOM C-STORE: " + hostPort(cfg.scp.bind, cfg.scp.port) + ", AE " + cfg.scp.aet, scannerWarning});
  if (cfg.scp.tlsPort != 0)
    notes.push_back({"DICOM TLS: " + hostPort(cfg.scp.bind, cfg.scp.tlsPort) + ", AE " + cfg.scp.aet, scannerWarning});
  if (!cfg.query.enabled) {
    notes.push_back({"query endpoint: disabled", ""});
  } else {
    const std::string scheme = cfg.query.tls() ? "https://" : "http://";
    std::string warning;
    if (isLoopbackAddress(cfg.query.bind))
      warning = "loopback only: clinics on other machines cannot reach it (set <query bind>, with TLS)";
    else if (!cfg.query.tls())
      warning = "plain HTTP on the network (allow-plain-http): only behind a TLS proxy";
    notes.push_back({"query endpoint: " + scheme + hostPort(cfg.query.bind, cfg.query.port) + "/v1/xml", warning});
  }
  return notes;
}

}  // namespace divitor::config
