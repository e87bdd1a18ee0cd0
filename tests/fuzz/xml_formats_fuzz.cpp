// libFuzzer target for the XML formats DIVITOR reads: the config file, render batch files,
// protocol requests (from clinics), protocol responses and exam manifests (read by the
// `divitor query` / `pull` clients) and series.xml (read for exam manifests). The first byte
// picks the reader (modulo 6: '0' config, '1' batch, '2' request, '3' response, '4' manifest,
// '5' series.xml, as the seeds in xml-corpus/ start), the rest is the document. Anything
// but a divitor::Error (a crash, a sanitizer report, another exception type, a hang) is a
// finding; a document that is read must survive writing and reading again.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include "core/batch/render_batch.h"
#include "core/config/config.h"
#include "core/dicom/series_xml.h"
#include "core/error/error.h"
#include "core/protocol/exam_manifest.h"
#include "core/protocol/request_xml.h"
#include "core/protocol/response_xml.h"

namespace {

// A document that was read must be written and read back (render batches: to the same
// value); a failure there is a finding too, not a refusal.
template <typename Write, typename Read>
void roundTrip(const Write& write, const Read& read) {
  try {
    read(write());
  } catch (...) {
    __builtin_trap();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace batch = divitor::batch;
  namespace protocol = divitor::protocol;
  if (size == 0) return 0;
  const std::string_view xml(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    switch (data[0] % 6) {
      case 0:
        divitor::config::parseConfig(xml, "fuzz.xml", std::filesystem::path("/nonexistent/base"));
        break;
      case 1: {
        const batch::RenderBatch b = batch::parseRenderBatch(xml, "fuzz.render.xml");
        roundTrip([&] { return batch::renderBatchToXml(b); },
                  [&](const std::string& again) {
                    if (!(batch::parseRenderBatch(again, "again") == b)) throw 0;
                  });
        break;
      }
      case 2: {
        const protocol::Request r = protocol::parseRequest(xml, "request");
        roundTrip([&] { return protocol::requestXml(r); },
                  [](const std::string& again) { protocol::parseRequest(again, "again"); });
        break;
      }
      case 3: {
        const protocol::Response r = protocol::parseResponse(xml, "response");
        roundTrip([&] { return protocol::responseXml(r); },
                  [](const std::string& again) { protocol::parseResponse(again, "again"); });
        break;
      }
      case 4:
        protocol::parseExamManifest(xml, "manifest.xml");
        break;
      case 5: {
        const std::string text(xml);
        const divitor::dicom::GenericHeader h = divitor::dicom::parseSeriesXml(text, "series.xml");
        roundTrip([&] { return divitor::dicom::seriesXmlString(h); },
                  [](const std::string& again) { divitor::dicom::parseSeriesXml(again, "again"); });
        break;
      }
    }
  } catch (const divitor::Error&) {
    // refused with a clear error: the expected outcome for most inputs
  }
  return 0;
}
