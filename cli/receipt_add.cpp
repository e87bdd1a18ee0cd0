// divitor receipt add EXAM --clinic NAME [...] --server URL --key LABKEY: registers the
// plaster's receipt through the query protocol (<register-receipt>), no XML by hand.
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
    "usage: divitor receipt add EXAM --clinic NAME [--patient-id ID] [--patient-name NAME]\n"
    "                           [--received YYYYMMDD] [--due YYYYMMDD] [--notes TEXT]\n"
    "                           --server URL --key LABKEY\n"
    "\n"
    "Registers the receipt of the plaster EXAM for the clinic NAME (the exam is created when\n"
    "it has not been scanned yet; a later receipt replaces the earlier one) and prints the\n"
    "exam as stored. Needs a lab key (divitor clinic add --lab).\n") + kClientOptionsUsage;

int runReceiptAdd(const std::vector<std::string>& argv) {
  const Args args(argv, {"server", "key", "cacert", "clinic", "patient-id", "patient-name", "received", "due", "notes"},
                  {"insecure", "help"});
  if (args.has("help")) {
    std::fputs(kUsage.c_str(), stdout);
    return 0;
  }
  if (args.positionals().size() != 1) throwUsage("receipt add needs exactly one EXAM\n" + kUsage);
  protocol::RegisterReceiptRequest request;
  request.exam = args.positionals()[0];
  request.receipt.clinic = args.required("clinic");
  request.receipt.patientId = args.value("patient-id").value_or("");
  request.receipt.patientName = args.value("patient-name").value_or("");
  request.receipt.receivedDate = args.value("received").value_or("");
  request.receipt.dueDate = args.value("due").value_or("");
  request.receipt.notes = args.value("notes").value_or("");
  HttpClient client = clientFromArgs(args);
  const protocol::Response response = sendRequest(client, request);
  const auto* updated = std::get_if<protocol::ExamUpdatedResponse>(&response);
  if (!updated) throwBadInput("server", "unexpected response element to <register-receipt>");
  printExamRecord(updated->exam);
  return 0;
}

const Registration reg{"receipt add", "register a plaster's receipt with the lab's archive (lab key)", runReceiptAdd};

}  // namespace

}  // namespace divitor::cli
