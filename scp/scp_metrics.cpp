#include "scp/scp_metrics.h"

#include <cstdio>

namespace divitor::scp {

ScpMetrics::ScpMetrics(metrics::Registry& r)
    : registry(r),
      associationsOpen(r.gauge("divitor_associations_open", "DICOM associations in progress")),
      associationsAccepted(r.counter("divitor_associations_total", "DICOM associations requested, by result",
                                     {{"result", "accepted"}})),
      associationsRefused(r.counter("divitor_associations_total", "DICOM associations requested, by result",
                                    {{"result", "refused"}})),
      instancesStored(r.counter("divitor_instances_stored_total", "instances stored (new or replacing, keep-newer)")),
      bytesStored(r.counter("divitor_store_bytes_total", "bytes of the instance files stored")),
      duplicates(r.counter("divitor_store_duplicates_total", "C-STOREs of an instance already stored, identical")),
      storeSeconds(r.histogram("divitor_store_duration_seconds", "one C-STORE: first byte of the dataset to the response",
                               metrics::latencyBounds())),
      seriesCompleted(r.counter("divitor_series_total", "series the tracker ended, by result", {{"result", "complete"}})),
      seriesFailed(r.counter("divitor_series_total", "series the tracker ended, by result", {{"result", "failed"}})) {}

void ScpMetrics::storeFailed(std::uint16_t status) {
  char hex[8];
  std::snprintf(hex, sizeof hex, "%04X", status);
  registry.counter("divitor_store_failures_total", "C-STOREs not stored, by DIMSE status", {{"status", hex}}).inc();
}

}  // namespace divitor::scp
