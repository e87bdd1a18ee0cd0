// divitor receipt add|show and divitor fields set against a real divitor-scp: the lab
// registers receipts and corrections through the protocol, never writing XML by hand.
#include <gtest/gtest.h>

#include "tests/ops/ops_node.h"

namespace divitor::ops::testing {
namespace {

RunResult cli(const Node& node, std::vector<std::string> args, const std::string& key) {
  args.insert(args.begin(), divitor::testing::binaryPath("divitor").string());
  args.insert(args.end(), {"--server", "http://127.0.0.1:" + std::to_string(node.queryPort()), "--key", key});
  return divitor::testing::run(args, std::chrono::seconds(60));
}

TEST(LabCommands, ReceiptAddShowAndFieldsSetThroughTheProtocol) {
  Node node;
  node.startScp();
  const std::string lab = node.addKey("lab", true), north = node.addKey("north", false), south = node.addKey("south", false);

  const RunResult added = cli(node,
                              {"receipt", "add", "E2026-0042", "--clinic", "north", "--patient-id", "P7", "--patient-name",
                               "Roe^Ann", "--received", "20261221", "--due", "20261228", "--notes", "upper cracked"},
                              lab);
  ASSERT_EQ(added.exitCode, 0) << added.out << added.err << node.logs();
  EXPECT_NE(added.out.find("exam E2026-0042  state registered  clinic north"), std::string::npos) << added.out;
  EXPECT_NE(added.out.find("receipt clinic north  patient-id P7  patient-name Roe^Ann  received 20261221  due 20261228"),
            std::string::npos)
      << added.out;
  EXPECT_NE(added.out.find("notes upper cracked"), std::string::npos);

  const RunResult set = cli(node, {"fields", "set", "E2026-0042", "box=12", "colour=blue"}, lab);
  ASSERT_EQ(set.exitCode, 0) << set.out << set.err;
  EXPECT_NE(set.out.find("field box = 12\nfield colour = blue\n"), std::string::npos) << set.out;
  const RunResult removed = cli(node, {"fields", "set", "E2026-0042", "colour="}, lab);
  ASSERT_EQ(removed.exitCode, 0) << removed.err;
  EXPECT_EQ(removed.out.find("colour"), std::string::npos) << removed.out;

  // The clinic sees its own exam; another clinic does not; a clinic key cannot write.
  const RunResult shown = cli(node, {"receipt", "show", "E2026-0042"}, north);
  ASSERT_EQ(shown.exitCode, 0) << shown.err;
  EXPECT_NE(shown.out.find("field box = 12"), std::string::npos) << shown.out;
  const RunResult other = cli(node, {"receipt", "show", "E2026-0042"}, south);
  EXPECT_EQ(other.exitCode, 1);
  EXPECT_NE(other.err.find("exam E2026-0042: not found"), std::string::npos) << other.err;
  const RunResult forbidden = cli(node, {"fields", "set", "E2026-0042", "box=13"}, north);
  EXPECT_EQ(forbidden.exitCode, 1);
  EXPECT_NE(forbidden.err.find("forbidden"), std::string::npos) << forbidden.err;

  // Bad input is named before anything is sent, or by the server.
  EXPECT_EQ(cli(node, {"fields", "set", "E2026-0042", "box"}, lab).exitCode, 2);
  EXPECT_EQ(cli(node, {"fields", "set", "E2026-0042", "a=1", "a=2"}, lab).exitCode, 2);
  EXPECT_EQ(cli(node, {"receipt", "add", "E2026-0043"}, lab).exitCode, 2) << "--clinic is required";
  const RunResult badCode = cli(node, {"receipt", "add", "../etc", "--clinic", "north"}, lab);
  EXPECT_EQ(badCode.exitCode, 1);
  EXPECT_NE(badCode.err.find("bad-request"), std::string::npos) << badCode.err;
  EXPECT_EQ(node.stopScp(), 0) << node.logs();
}

}  // namespace
}  // namespace divitor::ops::testing
