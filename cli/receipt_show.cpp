// divitor receipt show EXAM --server URL --key KEY: the exam's receipt and fields as the
// archive holds them (a <query-exams> for that code).
#include <cstdio>
#include <string>
#include <vector>

#include "cli/args.h"
#include "cli/command.h"
#include "cli/exam_record_print.h"
#include "cli/http_client.h"
#include "core/error/error.h"

namespace divitor::cli {

namespace {

const std::string kUsage = std::string(
    "usage: divitor receipt show EXAM --server URL --key KEY\n"
    "\n"
    "Prints the exam's state, clinic, receipt and supplementary fields; exit 1 when the key\n"
    "sees no such exam.\n") + kClientOptionsUsage;

int runReceiptShow(const std::vector<std::string>& argv) {
  const Args args(argv, {"server", "key", "cacert"}, {"insecure", "help"});
  if (args.has("help")) {
    std::fputs(kUsage.c_str(), stdout);
    return 0;
  }
  if (args.positionals().size() != 1) throwUsage("receipt show needs exactly one EXAM\n" + kUsage);
  protocol::QueryExamsRequest request;
  request.code = args.positionals()[0];
  HttpClient client = clientFromArgs(args);
  const protocol::Response response = sendRequest(client, request);
  const auto* list = std::get_if<protocol::ExamListResponse>(&response);
  if (!list) throwBadInput("server", "unexpected response element to <query-exams>");
  if (list->exams.empty()) throwBadInput("exam " + *request.code, "not found (or not visible with this key)");
  printExamRecord(list->exams.front());
  return 0;
}

const Registration reg{"receipt show", "print an exam's receipt and fields from the lab's archive", runReceiptShow};

}  // namespace

}  // namespace divitor::cli
