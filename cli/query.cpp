// divitor query --server URL --key KEY [filters] | --manifest EXAM: looks up exams in
// the lab's archive over the XML query protocol.
#include <cstdio>
#include <string>
#include <vector>

#include "cli/args.h"
#include "cli/command.h"
#include "cli/http_client.h"
#include "core/error/error.h"
#include "core/protocol/response_xml.h"

namespace divitor::cli {

namespace {

const std::string kUsage = std::string(
    "usage: divitor query --server URL --key KEY [--code EXAM] [--patient-id ID]\n"
    "                     [--patient-name TEXT] [--from YYYYMMDD] [--to YYYYMMDD] [--state STATE]\n"
    "                     [--clinic NAME] [--offset N] [--limit N] [--xml]\n"
    "       divitor query --server URL --key KEY --manifest EXAM [--xml]\n"
    "\n"
    "Lists the exams the key may see (newest study first, then by code), one per line:\n"
    "code, state, study date, clinic, patient ID; then the total. --manifest lists an exam's\n"
    "series, measurements and files (size, SHA-256). --xml prints the protocol response.\n"
    "\n"
    "  --code EXAM          that exam only        --patient-id ID      exact patient ID\n"
    "  --patient-name TEXT  substring, any case   --from/--to DATE     study date range\n"
    "  --state STATE        registered|receiving|queued|rendering|finished|failed\n"
    "  --clinic NAME        (lab keys) one clinic --offset N --limit N paging\n") + kClientOptionsUsage;

void printExams(const protocol::ExamListResponse& list) {
  for (const archive::ExamRecord& e : list.exams) {
    std::printf("%-20s %-10s %-8s %-16s %s\n", e.code.c_str(), archive::examStateName(e.state),
                e.studyDate.empty() ? "-" : e.studyDate.c_str(), e.clinic ? e.clinic->c_str() : "-",
                e.patientId.empty() ? "-" : e.patientId.c_str());
    if (!e.attention.empty()) std::printf("  attention: %s\n", e.attention.c_str());
  }
  std::printf("%zu of %lld exam(s) from offset %d\n", list.exams.size(), static_cast<long long>(list.total),
              list.offset);
}

void printManifest(const protocol::ManifestResponse& m) {
  std::printf("exam %s  state %s  clinic %s  study date %s\n", m.exam.code.c_str(), archive::examStateName(m.exam.state),
              m.exam.clinic ? m.exam.clinic->c_str() : "-", m.exam.studyDate.empty() ? "-" : m.exam.studyDate.c_str());
  for (const protocol::SeriesSummary& s : m.series)
    std::printf("series %s  %s  %s  %lld instance(s)  %s\n", s.uid.c_str(), s.arch.empty() ? "-" : s.arch.c_str(),
                s.state.c_str(), static_cast<long long>(s.instances), s.description.c_str());
  for (const protocol::Measurement& x : m.measurements) {
    const std::string where = (x.arch.empty() ? "" : " " + x.arch) + (x.tooth ? " tooth " + std::to_string(x.tooth) : "");
    if (x.absent.empty())
      std::printf("measurement %s%s = %s %s\n", x.name.c_str(), where.c_str(), x.value.c_str(), x.unit.c_str());
    else
      std::printf("measurement %s%s absent: %s\n", x.name.c_str(), where.c_str(), x.absent.c_str());
  }
  for (const protocol::Artifact& a : m.files)
    std::printf("file %s  %lld bytes  sha256 %s\n", a.name.c_str(), static_cast<long long>(a.size), a.sha256.c_str());
  if (!m.exam.attention.empty()) std::printf("attention %s\n", m.exam.attention.c_str());
  for (const protocol::MissingOutput& x : m.missing)
    std::printf("missing %s%s  stage %s: %s\n", x.output.c_str(), x.arch.empty() ? "" : (" " + x.arch).c_str(),
                x.stage.c_str(), x.reason.c_str());
}

int runQuery(const std::vector<std::string>& argv) {
  const Args args(argv,
                  {"server", "key", "cacert", "code", "patient-id", "patient-name", "from", "to", "state", "clinic",
                   "offset", "limit", "manifest"},
                  {"insecure", "xml", "help"});
  if (args.has("help")) {
    std::fputs(kUsage.c_str(), stdout);
    return 0;
  }
  if (!args.positionals().empty()) throwUsage("unexpected argument '" + args.positionals()[0] + "'\n" + kUsage);
  HttpClient client = clientFromArgs(args);
  protocol::Request request;
  if (auto exam = args.value("manifest")) {
    request = protocol::ExamManifestRequest{*exam};
  } else {
    protocol::QueryExamsRequest q;
    q.code = args.value("code");
    q.patientId = args.value("patient-id");
    q.patientName = args.value("patient-name");
    q.dateFrom = args.value("from");
    q.dateTo = args.value("to");
    if (auto state = args.value("state")) {
      q.state = archive::examStateFromName(*state);
      if (!q.state) throwUsage("--state " + *state + ": unknown exam state");
    }
    q.clinic = args.value("clinic");
    q.offset = args.integer("offset", 0);
    if (args.value("limit")) q.limit = args.integer("limit", 100);
    request = q;
  }
  const protocol::Response response = sendRequest(client, request);
  if (args.has("xml")) {
    std::fputs(protocol::responseXml(response).c_str(), stdout);
  } else if (const auto* list = std::get_if<protocol::ExamListResponse>(&response)) {
    printExams(*list);
  } else if (const auto* manifest = std::get_if<protocol::ManifestResponse>(&response)) {
    printManifest(*manifest);
  } else {
    throwBadInput("server", "unexpected response element");
  }
  return 0;
}

const Registration reg{"query", "look up exams in the lab's archive (XML query protocol)", runQuery};

}  // namespace

}  // namespace divitor::cli
