// config/divitor.xsd and the loader agree on the shipped file and on bad ones.
#include <gtest/gtest.h>

#include <string>

#include "core/config/config.h"
#include "core/error/error.h"
#include "tests/testing/schema_readme.h"
#include "tests/testing/testing.h"

namespace divitor::config {
namespace {

bool haveXmllint() { return testing::run({"sh", "-c", "command -v xmllint"}).exitCode == 0; }

int xmllintSchema(const std::filesystem::path& file, std::string* err = nullptr) {
  const auto xsd = testing::sourceDir() / "config" / "divitor.xsd";
  const auto r = testing::run({"xmllint", "--noout", "--nonet", "--schema", xsd.string(), file.string()});
  if (err) *err = r.err;
  return r.exitCode;
}

TEST(ConfigSchema, ShippedFileValidates) {
  ASSERT_TRUE(haveXmllint()) << "xmllint (libxml2-utils, installed by scripts/setup) not found";
  std::string err;
  EXPECT_EQ(xmllintSchema(testing::sourceDir() / "config" / "divitor.xml", &err), 0) << err;
}

TEST(ConfigSchema, FullFileValidatesAndLoads) {
  ASSERT_TRUE(haveXmllint()) << "xmllint (libxml2-utils, installed by scripts/setup) not found";
  testing::TempDir dir;
  const std::string xml = R"(<divitor>
  <log level="debug" file="d.log"/>
  <renderd workers="3" threads-per-worker="1" window="22:00-06:00, 12:00-13:30" job-timeout="2h" retries="0" memory-limit="2GiB"/>
  <scp aet="LAB" bind="127.0.0.2" port="104" stable-seconds="2m" duplicate-policy="keep-newer" max-pdu="16KiB">
    <allow calling-aet="CT01" host="10.0.0.5"/>
    <sop-classes><sop-class uid="1.2.840.10008.5.1.4.1.1.2"/></sop-classes>
    <allow host="10.0.0.6"/>
  </scp>
  <query enabled="false" tls-cert="c.pem" tls-key="k.pem"/>
  <arch-rules><rule regex="^a$" arch="both"/></arch-rules>
</divitor>)";
  testing::writeFile(dir / "c.xml", xml);
  std::string err;
  EXPECT_EQ(xmllintSchema(dir / "c.xml", &err), 0) << err;
  EXPECT_NO_THROW(loadConfig(dir / "c.xml"));
}

TEST(ConfigSchema, RefusesWhatTheLoaderRefuses) {
  ASSERT_TRUE(haveXmllint()) << "xmllint (libxml2-utils, installed by scripts/setup) not found";
  testing::TempDir dir;
  const std::vector<std::string> bad = {
      "<divitor><scpp/></divitor>",
      "<divitor><scp colour=\"red\"/></divitor>",
      "<divitor><scp port=\"99999\"/></divitor>",
      "<divitor><renderd job-timeout=\"1 hour\"/></divitor>",
      "<divitor><renderd window=\"22:00-6:00\"/></divitor>",
      "<divitor><renderd memory-limit=\"4 gigs\"/></divitor>",
      "<divitor><scp duplicate-policy=\"overwrite\"/></divitor>",
      "<divitor><log level=\"loud\"/></divitor>",
      "<divitor><scp/><scp/></divitor>",
      "<divitor><query enabled=\"maybe\"/></divitor>",
      "<config/>",
  };
  for (std::size_t i = 0; i < bad.size(); ++i) {
    const auto path = dir / ("bad" + std::to_string(i) + ".xml");
    testing::writeFile(path, bad[i]);
    EXPECT_NE(xmllintSchema(path), 0) << bad[i];
    EXPECT_THROW(loadConfig(path), Error) << bad[i];
  }
}

// The documentation's configuration table (docs/configuration.md) names every key the schema
// accepts (the schema the tests above check the loader against): a key added to the schema
// and not documented fails here.
TEST(ConfigSchema, ReadmeDocumentsEveryAttribute) {
  for (const std::string& missing : testing::attributesMissingFromReadme("divitor.xsd", "divitor", "Configuration"))
    ADD_FAILURE() << "docs, ## Configuration: no row for " << missing;
}

}  // namespace
}  // namespace divitor::config
