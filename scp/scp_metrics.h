#pragma once
// The Storage SCP's series in the metrics registry (served at GET /metrics by the query
// endpoint), looked up once so that the association workers update them lock-free.
#include <cstdint>

#include "core/metrics/registry.h"

namespace divitor::scp {

struct ScpMetrics {
  explicit ScpMetrics(metrics::Registry& registry);

  metrics::Registry& registry;
  metrics::Gauge& associationsOpen;
  metrics::Counter& associationsAccepted;
  metrics::Counter& associationsRefused;
  metrics::Counter& instancesStored;
  metrics::Counter& bytesStored;
  metrics::Counter& duplicates;
  metrics::Histogram& storeSeconds;
  metrics::Counter& seriesCompleted;
  metrics::Counter& seriesFailed;

  // divitor_store_failures_total{status="A700"}: one series per DIMSE status.
  void storeFailed(std::uint16_t status);
};

}  // namespace divitor::scp
