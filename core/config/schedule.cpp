#include "core/config/schedule.h"

#include <cstdio>

namespace divitor::config {

namespace {

constexpr int kMinutesPerDay = 24 * 60;

// "HH:MM" exactly (two digits each).
std::optional<int> parseClock(std::string_view t) {
  if (t.size() != 5 || t[2] != ':') return std::nullopt;
  for (std::size_t i : {0u, 1u, 3u, 4u})
    if (t[i] < '0' || t[i] > '9') return std::nullopt;
  const int hours = (t[0] - '0') * 10 + (t[1] - '0');
  const int minutes = (t[3] - '0') * 10 + (t[4] - '0');
  if (hours > 23 || minutes > 59) return std::nullopt;
  return hours * 60 + minutes;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

bool inside(const TimeWindow& w, int minute) {
  if (w.startMinute < w.endMinute) return minute >= w.startMinute && minute < w.endMinute;
  return minute >= w.startMinute || minute < w.endMinute;  // crosses midnight
}

std::string clockText(int minute) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%02d:%02d", minute / 60, minute % 60);
  return buf;
}

}  // namespace

bool Schedule::allows(int minuteOfDay) const {
  if (always) return true;
  for (const TimeWindow& w : windows)
    if (inside(w, minuteOfDay)) return true;
  return false;
}

int Schedule::minutesUntilOpen(int minuteOfDay) const {
  for (int ahead = 0; ahead < kMinutesPerDay; ++ahead)
    if (allows((minuteOfDay + ahead) % kMinutesPerDay)) return ahead;
  return kMinutesPerDay;  // unreachable for a parsed schedule: every window has a minute
}

std::string Schedule::toString() const {
  if (always) return "always";
  std::string out;
  for (const TimeWindow& w : windows) {
    if (!out.empty()) out += ",";
    out += clockText(w.startMinute) + "-" + clockText(w.endMinute);
  }
  return out;
}

std::optional<Schedule> parseSchedule(std::string_view text) {
  if (trim(text) == "always") return Schedule{};
  Schedule schedule{false, {}};
  while (true) {
    const std::size_t comma = text.find(',');
    const std::string_view item = trim(text.substr(0, comma));
    const std::size_t dash = item.find('-');
    if (dash == std::string_view::npos) return std::nullopt;
    const auto start = parseClock(item.substr(0, dash));
    const auto end = parseClock(item.substr(dash + 1));
    if (!start || !end || *start == *end) return std::nullopt;
    schedule.windows.push_back({*start, *end});
    if (comma == std::string_view::npos) break;
    text.remove_prefix(comma + 1);
  }
  return schedule;
}

}  // namespace divitor::config
