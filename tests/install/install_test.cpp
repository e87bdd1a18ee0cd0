// `cmake --install` and the Debian package put DIVITOR into service: every file in its FHS
// place, a production config that is the shipped one with absolute paths, units systemd
// accepts, and a .deb whose maintainer scripts create the user and folders in a fresh root
// and never delete the archive.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <regex>
#include <string>

#include "core/config/config.h"
#include "tests/testing/testing.h"

namespace divitor {
namespace {

namespace fs = std::filesystem;
using testing::run;

std::string all(const testing::RunResult& r) { return r.out + r.err; }

// The fresh roots below need root (unshare -m for the overlay; dpkg writes owners). Not
// root: skipped with a message, except under CI, where the suite must not pass by skipping.
#define REQUIRE_ROOT()                                                              \
  if (::geteuid() != 0) {                                                           \
    if (testing::inCi()) FAIL() << "the install tests need root under CI";          \
    GTEST_SKIP() << "not root: the fresh-root install tests are not run";           \
  }

fs::path installInto(const testing::TempDir& dir) {
  const fs::path dest = dir / "destdir";
  const auto r = run({"cmake", "--install", testing::binaryDir().string()}, std::chrono::seconds(120),
                     {"DESTDIR=" + dest.string()});
  EXPECT_EQ(r.exitCode, 0) << all(r);
  return dest;
}

TEST(Install, EveryFileInItsPlace) {
  testing::TempDir dir("divitor-install");
  const fs::path root = installInto(dir);
  for (const char* f : {"usr/bin/divitor", "usr/bin/divitor-scp", "usr/bin/divitor-renderd", "etc/divitor/divitor.xml",
                        "usr/share/divitor/schema/divitor.xsd", "usr/share/divitor/schema/protocol.xsd",
                        "usr/share/divitor/schema/render-batch.xsd", "usr/lib/systemd/system/divitor-scp.service",
                        "usr/lib/systemd/system/divitor-renderd.service", "usr/lib/sysusers.d/divitor.conf",
                        "usr/lib/tmpfiles.d/divitor.conf", "usr/share/doc/divitor/README.md"})
    EXPECT_TRUE(fs::is_regular_file(root / f)) << f;
  for (const char* bin : {"divitor", "divitor-scp", "divitor-renderd"}) {
    const auto r = run({(root / "usr/bin" / bin).string(), "--version"});
    EXPECT_EQ(r.exitCode, 0) << bin << ": " << all(r);
    EXPECT_EQ(r.out.rfind(std::string(bin) + " 0.", 0), 0u) << r.out;
    EXPECT_NE(r.out.find("(git "), std::string::npos) << r.out;
  }
}

// The production config is config/divitor.xml with the archive and the log at FHS places:
// loaded, it equals the shipped config in every other key.
TEST(Install, ProductionConfigIsTheShippedOneWithAbsolutePaths) {
  testing::TempDir dir("divitor-install");
  const fs::path root = installInto(dir);
  const config::Config production = config::loadConfig(root / "etc/divitor/divitor.xml");
  EXPECT_EQ(production.archive.root, "/var/lib/divitor");
  EXPECT_EQ(production.log.file, "/var/log/divitor/{program}.log");
  config::Config shipped = config::loadConfig(testing::sourceDir() / "config" / "divitor.xml");
  shipped.file = production.file;
  shipped.archive.root = production.archive.root;
  shipped.log.file = production.log.file;
  EXPECT_TRUE(shipped == production) << "the production config differs from config/divitor.xml in more than paths";
  // The binaries find it without --config (DIVITOR_CONFIG unset): the compiled-in path.
  const auto check = run({(root / "usr/bin/divitor-scp").string(), "--check-config"}, std::chrono::seconds(30),
                         {"DIVITOR_CONFIG="});
  EXPECT_NE(all(check).find("/etc/divitor/divitor.xml"), std::string::npos) << all(check);
}

// systemd-analyze verify sees the installed units with their binaries at /usr/bin: a
// read-only overlay of the install's usr/bin on /usr/bin, in a mount namespace of its own.
TEST(Install, SystemdAcceptsTheUnits) {
  REQUIRE_ROOT();
  ASSERT_EQ(run({"sh", "-c", "command -v systemd-analyze && command -v unshare"}).exitCode, 0)
      << "systemd-analyze/unshare missing (scripts/setup installs systemd)";
  testing::TempDir dir("divitor-install");
  const fs::path root = installInto(dir);
  const fs::path units = root / "usr/lib/systemd/system";
  const std::string overlay = "mount -t overlay overlay -o lowerdir=" + (root / "usr/bin").string() + ":/usr/bin /usr/bin && ";
  const std::string verify = "systemd-analyze verify " + (units / "divitor-scp.service").string() + " " +
                             (units / "divitor-renderd.service").string();
  const auto ok = run({"unshare", "-m", "sh", "-c", overlay + verify});
  EXPECT_EQ(ok.exitCode, 0) << all(ok);
  // The same check fails when a unit's binary is missing: it really looks.
  std::string unit = testing::readFile(units / "divitor-scp.service");
  const std::string from = "ExecStart=/usr/bin/divitor-scp";
  ASSERT_NE(unit.find(from), std::string::npos) << unit;
  unit.replace(unit.find(from), from.size(), "ExecStart=/usr/bin/divitor-scp-absent");
  testing::writeFile(dir / "broken.service", unit);
  const auto broken = run({"unshare", "-m", "sh", "-c", overlay + "systemd-analyze verify " + (dir / "broken.service").string()});
  EXPECT_NE(broken.exitCode, 0) << all(broken);
  EXPECT_NE(all(broken).find("divitor-scp-absent"), std::string::npos) << all(broken);
  for (const char* name : {"divitor-scp.service", "divitor-renderd.service"}) {
    const std::string text = testing::readFile(units / name);
    EXPECT_NE(text.find("Type=notify"), std::string::npos) << name;
    EXPECT_NE(text.find("WatchdogSec="), std::string::npos) << name;
    EXPECT_FALSE(std::regex_search(text, std::regex("@[A-Z_]+@"))) << name << ": an unconfigured @VARIABLE@";
  }
}

struct PackageRoot {
  testing::TempDir dir{"divitor-deb"};
  fs::path deb, root;
  PackageRoot() {
    const auto pack = run({"cpack", "-G", "DEB", "-B", (dir / "pkg").string(), "--config",
                           (testing::binaryDir() / "CPackConfig.cmake").string()},
                          std::chrono::seconds(300));
    EXPECT_EQ(pack.exitCode, 0) << all(pack);
    for (const auto& e : fs::directory_iterator(dir / "pkg"))
      if (e.path().extension() == ".deb") deb = e.path();
    root = dir / "root";
    fs::create_directories(root / "var/lib/dpkg/info");
    fs::create_directories(root / "var/lib/dpkg/updates");
    testing::writeFile(root / "var/lib/dpkg/status", "");
  }
  // dpkg on the fresh root; the maintainer scripts run outside a chroot with DPKG_ROOT set
  // (--force-script-chrootless): the root holds no shell or libraries to chroot into.
  testing::RunResult dpkg(const std::vector<std::string>& action) const {
    std::vector<std::string> argv{"dpkg", "--root=" + root.string(), "--force-not-root", "--force-script-chrootless",
                                  "--force-depends", "--log=/dev/null"};
    argv.insert(argv.end(), action.begin(), action.end());
    return run(argv, std::chrono::seconds(120));
  }
};

TEST(Package, InstallCreatesUserAndFoldersRemovalKeepsTheArchive) {
  REQUIRE_ROOT();
  ASSERT_EQ(run({"sh", "-c", "command -v cpack && command -v dpkg && command -v systemd-sysusers"}).exitCode, 0);
  PackageRoot p;
  ASSERT_FALSE(p.deb.empty()) << "cpack wrote no .deb";
  const auto info = run({"dpkg-deb", "--info", p.deb.string()});
  EXPECT_NE(info.out.find("postinst"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("postrm"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("libdcmtk"), std::string::npos) << "shlibdeps found no dependencies: " << info.out;

  const auto installed = p.dpkg({"-i", p.deb.string()});
  ASSERT_EQ(installed.exitCode, 0) << all(installed);
  const std::string passwd = testing::readFile(p.root / "etc/passwd");
  EXPECT_NE(passwd.find("divitor:x:"), std::string::npos) << passwd;
  EXPECT_NE(passwd.find(":/var/lib/divitor:/usr/sbin/nologin"), std::string::npos) << passwd;
  EXPECT_NE(testing::readFile(p.root / "etc/group").find("divitor:x:"), std::string::npos);
  const unsigned uid = static_cast<unsigned>(std::stoul(passwd.substr(passwd.find("divitor:x:") + 10)));
  for (const char* folder : {"var/lib/divitor", "var/log/divitor"}) {
    struct stat st {};
    ASSERT_EQ(::stat((p.root / folder).c_str(), &st), 0) << folder;
    EXPECT_TRUE(S_ISDIR(st.st_mode)) << folder;
    EXPECT_EQ(st.st_mode & 07777, 0750u) << folder;
    EXPECT_EQ(st.st_uid, uid) << folder << " not owned by divitor";
  }
  EXPECT_TRUE(fs::is_regular_file(p.root / "usr/bin/divitor-scp"));
  EXPECT_NE(testing::readFile(p.root / "var/lib/dpkg/status").find("Conffiles:\n /etc/divitor/divitor.xml"),
            std::string::npos);

  // An archive with data; remove, then purge: the archive stays (with the config on remove).
  testing::writeFile(p.root / "var/lib/divitor/index.sqlite", "index");
  testing::writeFile(p.root / "var/log/divitor/divitor-scp.log", "log");
  const auto removed = p.dpkg({"-r", "divitor"});
  ASSERT_EQ(removed.exitCode, 0) << all(removed);
  EXPECT_FALSE(fs::exists(p.root / "usr/bin/divitor-scp"));
  EXPECT_TRUE(fs::exists(p.root / "etc/divitor/divitor.xml")) << "remove must keep the conffile";
  EXPECT_EQ(testing::readFile(p.root / "var/lib/divitor/index.sqlite"), "index");
  const auto purged = p.dpkg({"-P", "divitor"});
  ASSERT_EQ(purged.exitCode, 0) << all(purged);
  EXPECT_EQ(testing::readFile(p.root / "var/lib/divitor/index.sqlite"), "index") << "purge deleted the archive";
  EXPECT_FALSE(fs::exists(p.root / "var/log/divitor")) << "purge keeps the logs";
  EXPECT_FALSE(fs::exists(p.root / "etc/divitor/divitor.xml"));
  EXPECT_NE(all(purged).find("the archive /var/lib/divitor"), std::string::npos) << all(purged);
}

}  // namespace
}  // namespace divitor
