#include "core/config/config.h"
#include "core/config/listeners.h"

#include <gtest/gtest.h>

#include <fstream>
#include <thread>

#include "core/error/error.h"
#include "tests/testing/testing.h"

namespace divitor::config {
namespace {

using std::chrono::seconds;

// The message of the BadInput a config text raises (empty when it loads).
std::string errorOf(const std::string& xml) {
  try {
    parseConfig(xml, "c.xml", "/etc/divitor");
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput) << e.what();
    return e.what();
  }
  return "";
}

TEST(Config, DefaultsWorkForADemo) {
  const Config c = defaultConfig("/srv/demo");
  EXPECT_EQ(c.archive.root, "/srv/demo/archive");
  EXPECT_EQ(c.archive.spoolPendingDir(), "/srv/demo/archive/spool/pending");
  EXPECT_EQ(c.archive.indexPath(), "/srv/demo/archive/index.sqlite");
  EXPECT_EQ(c.scp.aet, "DIVITOR");
  EXPECT_EQ(c.scp.bind, "127.0.0.1");
  EXPECT_EQ(c.scp.port, 11112);
  EXPECT_EQ(c.scp.stable, seconds(30));
  EXPECT_EQ(c.scp.duplicatePolicy, DuplicatePolicy::Reject);
  EXPECT_EQ(c.scp.sopClasses, defaultSopClasses());
  EXPECT_TRUE(c.scp.allow.empty());
  EXPECT_EQ(c.query.bind, "127.0.0.1");
  EXPECT_FALSE(c.query.tls());
  EXPECT_TRUE(c.renderd.window.always);
  EXPECT_EQ(c.renderd.workers, std::max(1, static_cast<int>(std::thread::hardware_concurrency())));
  EXPECT_EQ(c.renderd.jobTimeout, seconds(3600));
  EXPECT_EQ(c.renderd.retries, 2);
  EXPECT_EQ(c.log.level, "info");
  EXPECT_EQ(c.archRules, defaultArchRules());
}

TEST(Config, MinimalFileGivesDefaults) {
  EXPECT_EQ(parseConfig("<divitor/>", "c.xml", "/etc/divitor"), defaultConfig("/etc/divitor"));
}

TEST(Config, PostgresqlIndex) {
  const Config c = parseConfig(
      "<divitor><archive root=\"/srv/shared\" index=\"postgresql\" "
      "connection=\"postgresql:///divitor?host=/run/postgresql\" password-file=\"secrets/db\"/></divitor>",
      "c.xml", "/etc/divitor");
  EXPECT_EQ(c.archive.index, IndexKind::Postgresql);
  EXPECT_EQ(c.archive.connection, "postgresql:///divitor?host=/run/postgresql");
  EXPECT_EQ(c.archive.passwordFile, "/etc/divitor/secrets/db");  // relative to the config's folder
  EXPECT_EQ(defaultConfig("/etc/divitor").archive.index, IndexKind::Sqlite);
}

TEST(Config, FullFile) {
  const std::string xml = R"(<?xml version="1.0"?>
<divitor>
  <archive root="/var/lib/divitor" sync="full"/>
  <scp aet="LAB" bind="0.0.0.0" port="104" max-associations="4" stable-seconds="2m"
       duplicate-policy="keep-newer" network-timeout="5s" stop-timeout="0" max-pdu="16KiB">
    <allow calling-aet="CT01"/>
    <allow calling-aet="CT02" host="10.0.0.5"/>
    <allow host="::1"/>
    <sop-classes><sop-class uid="1.2.840.10008.5.1.4.1.1.2"/></sop-classes>
  </scp>
  <arch-rules>
    <rule field="protocol-name" regex="^OK$" arch="mandible"/>
    <rule contains="oben" arch="maxillary"/>
  </arch-rules>
  <query enabled="false" bind="::" port="8443" tls-cert="tls/c.pem" tls-key="/k.pem" threads="4"
         max-body="2MiB" max-headers="10" max-header-bytes="4KiB" request-timeout="1m"
         max-connections="5" page-size="20" max-page-size="50"/>
  <renderd workers="3" threads-per-worker="2" window="22:00-06:00, 12:00-13:30" job-timeout="2h" retries="0"
           retry-backoff="0" memory-limit="2GiB" lease="30s" poll="1s"/>
  <log level="debug" file="log/d.log"/>
</divitor>)";
  const Config c = parseConfig(xml, "c.xml", "/etc/divitor");
  EXPECT_EQ(c.archive.root, "/var/lib/divitor");
  EXPECT_TRUE(c.archive.fullSync);
  EXPECT_EQ(c.scp.aet, "LAB");
  EXPECT_EQ(c.scp.bind, "0.0.0.0");
  EXPECT_EQ(c.scp.port, 104);
  EXPECT_EQ(c.scp.maxAssociations, 4);
  EXPECT_EQ(c.scp.stable, seconds(120));
  EXPECT_EQ(c.scp.duplicatePolicy, DuplicatePolicy::KeepNewer);
  EXPECT_EQ(c.scp.networkTimeout, seconds(5));
  EXPECT_EQ(c.scp.stopTimeout, seconds(0));
  EXPECT_EQ(c.scp.maxPdu, 16384u);
  ASSERT_EQ(c.scp.allow.size(), 3u);
  EXPECT_EQ(c.scp.allow[0], (AllowEntry{"CT01", ""}));
  EXPECT_EQ(c.scp.allow[1], (AllowEntry{"CT02", "10.0.0.5"}));
  EXPECT_EQ(c.scp.allow[2], (AllowEntry{"", "::1"}));
  EXPECT_EQ(c.scp.sopClasses, std::vector<std::string>{"1.2.840.10008.5.1.4.1.1.2"});
  ASSERT_EQ(c.archRules.size(), 2u);
  EXPECT_EQ(c.archRules[0], (ArchRule{ArchField::ProtocolName, true, "^OK$", batch::Arch::Mandible}));
  EXPECT_EQ(c.archRules[1], (ArchRule{ArchField::Any, false, "oben", batch::Arch::Maxillary}));
  EXPECT_FALSE(c.query.enabled);
  EXPECT_EQ(c.query.bind, "::");
  EXPECT_EQ(c.query.port, 8443);
  EXPECT_EQ(c.query.tlsCert, "/etc/divitor/tls/c.pem");
  EXPECT_EQ(c.query.tlsKey, "/k.pem");
  EXPECT_TRUE(c.query.tls());
  EXPECT_EQ(c.query.threads, 4);
  EXPECT_EQ(c.query.maxBody, 2u << 20);
  EXPECT_EQ(c.query.maxHeaders, 10);
  EXPECT_EQ(c.query.maxHeaderBytes, 4096u);
  EXPECT_EQ(c.query.requestTimeout, seconds(60));
  EXPECT_EQ(c.query.maxConnections, 5);
  EXPECT_EQ(c.query.pageSize, 20);
  EXPECT_EQ(c.query.maxPageSize, 50);
  EXPECT_EQ(c.renderd.workers, 3);
  EXPECT_EQ(c.renderd.threadsPerWorker, 2);
  EXPECT_FALSE(c.renderd.window.always);
  EXPECT_EQ(c.renderd.window.toString(), "22:00-06:00,12:00-13:30");
  EXPECT_EQ(c.renderd.jobTimeout, seconds(7200));
  EXPECT_EQ(c.renderd.retries, 0);
  EXPECT_EQ(c.renderd.retryBackoff, seconds(0));
  EXPECT_EQ(c.renderd.memoryLimit, 2ull << 30);
  EXPECT_EQ(c.renderd.lease, seconds(30));
  EXPECT_EQ(c.renderd.poll, seconds(1));
  EXPECT_EQ(c.log.level, "debug");
  EXPECT_EQ(c.log.file, "/etc/divitor/log/d.log");
}

TEST(Config, ShippedFileLoadsWithTheDefaults) {
  const auto file = testing::sourceDir() / "config" / "divitor.xml";
  const Config c = loadConfig(file);
  Config expected = defaultConfig(file.parent_path());
  expected.file = std::filesystem::absolute(file);
  EXPECT_EQ(c, expected);  // every key present in the file carries its default
}

TEST(Config, LoadResolvesPathsAgainstTheFilesFolder) {
  testing::TempDir dir;
  testing::writeFile(dir / "d.xml", "<divitor><archive root=\"store\"/></divitor>");
  EXPECT_EQ(loadConfig(dir / "d.xml").archive.root, dir.path() / "store");
}

TEST(Config, MissingFileIsIo) {
  try {
    loadConfig("/nonexistent/divitor.xml");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Io);
    EXPECT_NE(std::string(e.what()).find("/nonexistent/divitor.xml"), std::string::npos);
  }
}

struct BadCase {
  const char* name;
  std::string xml;
  std::string expected;  // a part of the message, with the line
};

class ConfigMalformed : public ::testing::TestWithParam<BadCase> {};

TEST_P(ConfigMalformed, NamesLineAndAttribute) {
  const std::string message = errorOf(GetParam().xml);
  EXPECT_NE(message.find(GetParam().expected), std::string::npos) << "message: " << message;
}

const std::string head = "<divitor>\n";
INSTANTIATE_TEST_SUITE_P(
    Cases, ConfigMalformed,
    ::testing::Values(
        BadCase{"UnknownElement", head + "\n<scpp/></divitor>", "c.xml:3: <scpp>: unknown element inside <divitor>"},
        BadCase{"UnknownAttribute", head + "<scp port=\"1\" colour=\"red\"/></divitor>",
                "c.xml:2: <scp colour=\"red\">: unknown attribute"},
        BadCase{"UnknownChild", head + "<scp>\n  <deny/></scp></divitor>", "c.xml:3: <deny>: unknown element"},
        BadCase{"PortTooLarge", head + "<scp port=\"99999\"/></divitor>",
                "c.xml:2: <scp port=\"99999\">: out of range 1..65535"},
        BadCase{"PortNotNumber", head + "<scp port=\"eleven\"/></divitor>", "c.xml:2: <scp port=\"eleven\">: not an integer"},
        BadCase{"PortZero", head + "<scp port=\"0\"/></divitor>", "<scp port=\"0\">: out of range"},
        BadCase{"PortTrailingText", head + "<query port=\"80x\"/></divitor>", "c.xml:2: <query port=\"80x\">: not an integer"},
        BadCase{"BadDuration", head + "<renderd job-timeout=\"1 hour\"/></divitor>",
                "c.xml:2: <renderd job-timeout=\"1 hour\">: not a duration"},
        BadCase{"NegativeDuration", head + "<scp stable-seconds=\"-5\"/></divitor>",
                "c.xml:2: <scp stable-seconds=\"-5\">: not a duration"},
        BadCase{"SubSecondDuration", head + "<scp stable-seconds=\"500ms\"/></divitor>", "must be whole seconds"},
        BadCase{"DurationOutOfRange", head + "<scp stable-seconds=\"0\"/></divitor>", "<scp stable-seconds=\"0\">: out of range"},
        BadCase{"BadWindow", head + "<renderd window=\"22:00-6:00\"/></divitor>", "c.xml:2: <renderd window=\"22:00-6:00\">"},
        BadCase{"WindowHour24", head + "<renderd window=\"24:00-06:00\"/></divitor>", "<renderd window=\"24:00-06:00\">"},
        BadCase{"WindowEmptyItem", head + "<renderd window=\"22:00-06:00,\"/></divitor>", "<renderd window="},
        BadCase{"WindowStartIsEnd", head + "<renderd window=\"06:00-06:00\"/></divitor>", "<renderd window="},
        BadCase{"BadSize", head + "<renderd memory-limit=\"4 gigs\"/></divitor>", "<renderd memory-limit=\"4 gigs\">: not a size"},
        BadCase{"SizeTooSmall", head + "<renderd memory-limit=\"1MiB\"/></divitor>", "<renderd memory-limit=\"1MiB\">: out of range"},
        BadCase{"BadWorkers", head + "<renderd workers=\"0\"/></divitor>", "<renderd workers=\"0\">: out of range"},
        BadCase{"BadThreadsPerWorker", head + "<renderd threads-per-worker=\"65\"/></divitor>",
                "<renderd threads-per-worker=\"65\">: out of range"},
        BadCase{"BadAet", head + "<scp aet=\"A\\B\"/></divitor>", "<scp aet=\"A\\B\">: an AE title"},
        BadCase{"LongAet", head + "<scp aet=\"ABCDEFGHIJKLMNOPQ\"/></divitor>", "<scp aet="},
        BadCase{"BadBind", head + "<scp bind=\"example.org\"/></divitor>", "<scp bind=\"example.org\">: not a numeric"},
        BadCase{"Ipv6ScpBind", head + "<scp bind=\"::1\"/></divitor>", "<scp bind=\"::1\">: not a numeric IPv4 address"},
        BadCase{"BadPolicy", head + "<scp duplicate-policy=\"overwrite\"/></divitor>", "expected reject or keep-newer"},
        BadCase{"EmptyAllow", head + "<scp>\n<allow/></scp></divitor>", "c.xml:3: <allow>: needs calling-aet or host"},
        BadCase{"BadAllowHost", head + "<scp><allow host=\"ct.local\"/></scp></divitor>", "<allow host=\"ct.local\">"},
        BadCase{"BadSopClass", head + "<scp><sop-classes><sop-class uid=\"1.2.x\"/></sop-classes></scp></divitor>",
                "<sop-class uid=\"1.2.x\">: not a DICOM UID"},
        BadCase{"NoSopClass", head + "<scp><sop-classes/></scp></divitor>", "<sop-classes>: no <sop-class>"},
        BadCase{"TwoScpSections", head + "<scp/>\n<scp/></divitor>", "c.xml:3: <scp>: given more than once"},
        BadCase{"TextContent", head + "<scp>hello</scp></divitor>", "c.xml:2: <scp>: text content is not allowed"},
        BadCase{"RuleWithoutPattern", head + "<arch-rules><rule arch=\"both\"/></arch-rules></divitor>",
                "needs exactly one of contains or regex"},
        BadCase{"RuleBadRegex", head + "<arch-rules>\n<rule regex=\"(\" arch=\"both\"/></arch-rules></divitor>",
                "c.xml:3: <rule regex=\"(\">: not a valid regular expression"},
        BadCase{"RuleBadArch", head + "<arch-rules><rule contains=\"x\" arch=\"upper\"/></arch-rules></divitor>",
                "<rule arch=\"upper\">: expected maxillary, mandible or both"},
        BadCase{"RuleBadField", head + "<arch-rules><rule field=\"modality\" contains=\"x\" arch=\"both\"/></arch-rules></divitor>",
                "<rule field=\"modality\">"},
        BadCase{"TlsCertWithoutKey", head + "<query tls-cert=\"c.pem\"/></divitor>", "tls-cert and tls-key go together"},
        BadCase{"PageSizeAboveMax", head + "<query page-size=\"10\" max-page-size=\"5\"/></divitor>", "larger than max-page-size"},
        BadCase{"BadLogLevel", head + "<log level=\"loud\"/></divitor>", "<log level=\"loud\">"},
        BadCase{"BadBoolean", head + "<query enabled=\"maybe\"/></divitor>", "<query enabled=\"maybe\">: expected true or false"},
        BadCase{"BadSync", head + "<archive sync=\"always\"/></divitor>", "<archive sync=\"always\">"},
        BadCase{"EmptyRoot", head + "<archive root=\"\"/></divitor>", "<archive root=\"\">: must not be empty"},
        BadCase{"BadIndex", head + "<archive index=\"mysql\"/></divitor>", "<archive index=\"mysql\">: expected sqlite or postgresql"},
        BadCase{"PostgresqlWithoutConnection", head + "<archive index=\"postgresql\"/></divitor>",
                "<archive index=\"postgresql\">: index=\"postgresql\" needs a connection attribute"},
        BadCase{"ConnectionWithSqlite", head + "<archive connection=\"dbname=x\"/></divitor>",
                "<archive connection=\"dbname=x\">: only with index=\"postgresql\""},
        BadCase{"PasswordFileWithSqlite", head + "<archive password-file=\"pw\"/></divitor>",
                "<archive password-file=\"pw\">: only with index=\"postgresql\""},
        BadCase{"WrongRoot", "<config/>", "c.xml:1: <config>: expected <divitor>"},
        BadCase{"TruncatedXml", head + "<scp port=\"11112\"\n", "c.xml:2: malformed XML"},
        BadCase{"UnclosedRoot", head + "<scp/>\n", "c.xml:2: malformed XML"},
        BadCase{"NotXml", "port = 11112\n", "malformed XML"},
        BadCase{"EmptyFile", "", "c.xml:1: empty document"},
        BadCase{"BlankFile", "\n\n  \n", "c.xml:1: empty document"},
        BadCase{"BinaryGarbage", std::string("\x00\x01\x02\xff\xfe", 5), "c.xml:1: "},
        BadCase{"Dtd", "<?xml version=\"1.0\"?>\n<!DOCTYPE divitor [ <!ENTITY x \"y\"> ]>\n<divitor/>",
                "c.xml:2: DTD and entity declarations are not allowed"},
        BadCase{"BillionLaughs",
                "<!DOCTYPE d [\n<!ENTITY a \"aaaaaaaaaa\">\n<!ENTITY b \"&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;\">\n]>\n"
                "<divitor><log level=\"&b;\"/></divitor>",
                "c.xml:1: DTD and entity declarations are not allowed"},
        BadCase{"ExternalEntity", "<!DOCTYPE d SYSTEM \"file:///etc/passwd\">\n<divitor/>", "DTD and entity"},
        BadCase{"TooDeep", head + std::string(200, '<') + "</divitor>", "c.xml:2: malformed XML"},
        BadCase{"DeepNesting", [] {
                  std::string s = "<divitor>";
                  for (int i = 0; i < 20; ++i) s += "<scp>";
                  for (int i = 0; i < 20; ++i) s += "</scp>";
                  return s + "</divitor>";
                }(), "nested deeper than"}),
    [](const ::testing::TestParamInfo<BadCase>& c) { return std::string(c.param.name); });

TEST(Config, AttributeOnAContinuationLineIsNamedByItsLine) {
  const std::string xml = "<divitor>\n<scp aet=\"LAB\"\n     note=\"a port=9 > b\"\n     port=\"99999\"/>\n</divitor>";
  // "note" is unknown and comes first; with it removed, port is the error on line 4.
  EXPECT_NE(errorOf(xml).find("c.xml:3: <scp note="), std::string::npos) << errorOf(xml);
  const std::string fixed = "<divitor>\n<scp aet=\"LAB\"\n     stable-seconds=\"30\"\n     port=\"99999\"/>\n</divitor>";
  EXPECT_NE(errorOf(fixed).find("c.xml:4: <scp port=\"99999\">"), std::string::npos) << errorOf(fixed);
  // A missing attribute is named at its element's line.
  EXPECT_NE(errorOf("<divitor>\n<scp>\n<sop-classes>\n<sop-class/></sop-classes></scp></divitor>").find("c.xml:4: <sop-class uid>: missing"),
            std::string::npos);
}

TEST(Config, HugeFileIsRefusedBeforeParsing) {
  std::string xml = "<divitor>";
  xml += std::string(2 << 20, ' ');
  xml += "</divitor>";
  EXPECT_NE(errorOf(xml).find("larger than the limit"), std::string::npos);
}

TEST(Config, UnknownEntityReferenceIsNotExpanded) {
  // No DTD: an undeclared entity stays literal text, so the level is simply wrong.
  EXPECT_NE(errorOf("<divitor><log level=\"&xxe;\"/></divitor>").find("<log level="), std::string::npos);
}

}  // namespace
}  // namespace divitor::config

namespace divitor::config {
namespace {

// Issue 19's keys: dataset bounds, ARTIM / idle timeouts, per-host limits, trusted re-senders.
TEST(Config, HostilePeerLimitsLoadAndAreRangeChecked) {
  const Config c = parseConfig(
      "<divitor><scp max-dataset-depth=\"6000\" max-dataset-elements=\"1000\" max-element-length=\"64MiB\""
      " max-inflated-size=\"1GiB\" artim-timeout=\"5s\" idle-timeout=\"2m\" max-connections-per-host=\"3\">"
      "<trusted-resender calling-aet=\"PACS1\"/><trusted-resender calling-aet=\"PACS2\"/></scp>"
      "<query max-connections-per-host=\"4\" max-pending-headers=\"5\"/></divitor>",
      "c.xml", "/etc/divitor");
  EXPECT_EQ(c.scp.maxDatasetDepth, 6000);
  EXPECT_EQ(c.scp.maxDatasetElements, 1000u);
  EXPECT_EQ(c.scp.maxElementLength, 64u << 20);
  EXPECT_EQ(c.scp.maxInflatedSize, 1u << 30);
  EXPECT_EQ(c.scp.artimTimeout, seconds(5));
  EXPECT_EQ(c.scp.idleTimeout, seconds(120));
  EXPECT_EQ(c.scp.maxConnectionsPerHost, 3);
  EXPECT_EQ(c.scp.trustedResenders, (std::vector<std::string>{"PACS1", "PACS2"}));
  EXPECT_EQ(c.query.maxConnectionsPerHost, 4);
  EXPECT_EQ(c.query.maxPendingHeaders, 5);
  const Config d = defaultConfig("/etc/divitor");
  EXPECT_EQ(d.scp.maxDatasetDepth, 64);
  EXPECT_EQ(d.scp.maxInflatedSize, 256u << 20);
  EXPECT_EQ(d.scp.maxConnectionsPerHost, 8);
  EXPECT_EQ(d.query.maxConnectionsPerHost, 32);
  for (const char* bad : {"<divitor><scp max-dataset-depth=\"0\"/></divitor>",
                          "<divitor><scp max-dataset-depth=\"10001\"/></divitor>",
                          "<divitor><scp max-dataset-elements=\"99\"/></divitor>",
                          "<divitor><scp max-element-length=\"5GiB\"/></divitor>",
                          "<divitor><scp max-inflated-size=\"1KiB\"/></divitor>",
                          "<divitor><scp max-inflated-size=\"17GiB\"/></divitor>",
                          "<divitor><scp artim-timeout=\"0s\"/></divitor>",
                          "<divitor><scp idle-timeout=\"2h\"/></divitor>",
                          "<divitor><scp max-connections-per-host=\"257\"/></divitor>",
                          "<divitor><scp><trusted-resender/></scp></divitor>",
                          "<divitor><scp><trusted-resender calling-aet=\"A\\B\"/></scp></divitor>",
                          "<divitor><query max-pending-headers=\"0\"/></divitor>"}) {
    EXPECT_NE(errorOf(bad), "") << bad;
  }
}

}  // namespace
}  // namespace divitor::config

namespace divitor::config {
namespace {

// Issue 23: the disk floor, the log rotation, and plain HTTP off loopback.
TEST(ConfigOps, FloorRotationAndPlainHttpOffLoopback) {
  const Config d = parseConfig("<divitor/>", "c.xml", "/etc/divitor");
  EXPECT_EQ(d.archive.minFree, 1ull << 30);
  EXPECT_EQ(d.log.maxFileSize, 64ull << 20);
  EXPECT_EQ(d.log.maxFiles, 5);
  EXPECT_FALSE(d.query.allowPlainHttp);
  const Config c = parseConfig(
      "<divitor><archive min-free=\"0\"/><log max-file-size=\"1MiB\" max-files=\"2\"/></divitor>", "c.xml", "/etc/divitor");
  EXPECT_EQ(c.archive.minFree, 0u);
  EXPECT_EQ(c.log.maxFileSize, 1u << 20);
  EXPECT_EQ(c.log.maxFiles, 2);
  EXPECT_THROW(parseConfig("<divitor><log max-files=\"0\"/></divitor>", "c.xml", "/"), Error);
  EXPECT_THROW(parseConfig("<divitor><log max-file-size=\"1KiB\"/></divitor>", "c.xml", "/"), Error);
  EXPECT_THROW(parseConfig("<divitor><archive min-free=\"lots\"/></divitor>", "c.xml", "/"), Error);
  // A clinic-facing bind without TLS: refused, naming the attribute and the way out.
  try {
    parseConfig("<divitor>\n<query bind=\"0.0.0.0\"/></divitor>", "c.xml", "/");
    ADD_FAILURE() << "plain HTTP on 0.0.0.0 accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("c.xml:2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("allow-plain-http"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(parseConfig("<divitor><query bind=\"0.0.0.0\" allow-plain-http=\"true\"/></divitor>", "c.xml", "/"));
  EXPECT_NO_THROW(parseConfig("<divitor><query bind=\"192.0.2.7\" tls-cert=\"c.pem\" tls-key=\"k.pem\"/></divitor>", "c.xml", "/"));
  EXPECT_NO_THROW(parseConfig("<divitor><query bind=\"127.0.0.2\"/></divitor>", "c.xml", "/"));
  EXPECT_NO_THROW(parseConfig("<divitor><query bind=\"::1\"/></divitor>", "c.xml", "/"));
  EXPECT_NO_THROW(parseConfig("<divitor><query enabled=\"false\" bind=\"0.0.0.0\"/></divitor>", "c.xml", "/"));
  EXPECT_TRUE(isLoopbackAddress("127.1.2.3"));
  EXPECT_FALSE(isLoopbackAddress("128.0.0.1"));
  EXPECT_FALSE(isLoopbackAddress("::2"));
}

TEST(ConfigOps, ListenersSayWhereTheyBindAndWhoCannotReachThem) {
  Config c = parseConfig("<divitor><scp bind=\"192.0.2.5\" port=\"104\"/><query bind=\"127.0.0.1\"/></divitor>", "c.xml", "/");
  auto notes = describeListeners(c);
  ASSERT_EQ(notes.size(), 2u);
  EXPECT_EQ(notes[0].line, "DICOM C-STORE: 192.0.2.5:104, AE DIVITOR");
  EXPECT_EQ(notes[0].warning, "");
  EXPECT_EQ(notes[1].line, "query endpoint: http://127.0.0.1:8080/v1/xml");
  EXPECT_NE(notes[1].warning.find("clinics on other machines cannot reach it"), std::string::npos);
  c = parseConfig("<divitor><query bind=\"::\" allow-plain-http=\"true\"/></divitor>", "c.xml", "/");
  notes = describeListeners(c);
  EXPECT_NE(notes[0].warning.find("a scanner on another machine cannot reach it"), std::string::npos);
  EXPECT_EQ(notes[1].line, "query endpoint: http://[::]:8080/v1/xml");
  EXPECT_NE(notes[1].warning.find("plain HTTP on the network"), std::string::npos);
}

}  // namespace
}  // namespace divitor::config
