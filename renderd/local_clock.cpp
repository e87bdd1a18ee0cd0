#include "renderd/local_clock.h"

#include <cstdlib>
#include <ctime>
#include <fstream>
#include <string>

namespace divitor::renderd {

namespace {
int fakeMinute(const char* file) {
  std::ifstream in(file);
  std::string text;
  if (!(in >> text) || text.size() != 5 || text[2] != ':') return -1;
  try {
    const int h = std::stoi(text.substr(0, 2)), m = std::stoi(text.substr(3, 2));
    if (h < 0 || h > 23 || m < 0 || m > 59) return -1;
    return h * 60 + m;
  } catch (const std::exception&) {
    return -1;
  }
}
}  // namespace

int localMinuteOfDay() {
  if (const char* file = std::getenv("DIVITOR_FAKE_CLOCK_FILE")) {
    const int m = fakeMinute(file);
    if (m >= 0) return m;
  }
  const std::time_t now = std::time(nullptr);
  std::tm local{};
  ::localtime_r(&now, &local);
  return local.tm_hour * 60 + local.tm_min;
}

}  // namespace divitor::renderd
