// divitor fields set EXAM NAME=VALUE... --server URL --key LABKEY: the lab's supplementary
// fields of an exam through the query protocol (<set-fields>); NAME= removes a field.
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
    "usage: divitor fields set EXAM NAME=VALUE [NAME=VALUE...] --server URL --key LABKEY\n"
    "\n"
    "Sets supplementary fields of the exam (corrections, box numbers, ...); an empty VALUE\n"
    "removes the field. Prints the exam as stored. Needs a lab key.\n") + kClientOptionsUsage;

int runFieldsSet(const std::vector<std::string>& argv) {
  const Args args(argv, {"server", "key", "cacert"}, {"insecure", "help"});
  if (args.has("help")) {
    std::fputs(kUsage.c_str(), stdout);
    return 0;
  }
  const auto& words = args.positionals();
  if (words.size() < 2) throwUsage("fields set needs EXAM and at least one NAME=VALUE\n" + kUsage);
  protocol::SetFieldsRequest request;
  request.exam = words[0];
  for (std::size_t i = 1; i < words.size(); ++i) {
    const auto eq = words[i].find('=');
    if (eq == std::string::npos || eq == 0) throwUsage("'" + words[i] + "': expected NAME=VALUE");
    if (!request.fields.emplace(words[i].substr(0, eq), words[i].substr(eq + 1)).second)
      throwUsage("field '" + words[i].substr(0, eq) + "' given twice");
  }
  HttpClient client = clientFromArgs(args);
  const protocol::Response response = sendRequest(client, request);
  const auto* updated = std::get_if<protocol::ExamUpdatedResponse>(&response);
  if (!updated) throwBadInput("server", "unexpected response element to <set-fields>");
  printExamRecord(updated->exam);
  return 0;
}

const Registration reg{"fields set", "set or remove an exam's supplementary fields (lab key)", runFieldsSet};

}  // namespace

}  // namespace divitor::cli
