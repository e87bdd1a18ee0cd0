#pragma once
// When renderd may start jobs: "always", or comma-separated local-time windows
// "22:00-06:00,12:00-13:00". A window whose end is at or before its start crosses midnight.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace divitor::config {

struct TimeWindow {
  int startMinute = 0, endMinute = 0;  // minutes since local midnight, 0..1439; start != end
  friend bool operator==(const TimeWindow&, const TimeWindow&) = default;
};

struct Schedule {
  bool always = true;
  std::vector<TimeWindow> windows;  // used when !always; non-empty then
  // minuteOfDay: 0..1439 local time. A window includes its start and excludes its end.
  bool allows(int minuteOfDay) const;
  // Minutes from minuteOfDay until a window opens (0 when allowed now).
  int minutesUntilOpen(int minuteOfDay) const;
  std::string toString() const;  // "always" or "22:00-06:00,..."
  friend bool operator==(const Schedule&, const Schedule&) = default;
};

// nullopt when malformed (hours 0-23, minutes 0-59, two digits each, start != end).
std::optional<Schedule> parseSchedule(std::string_view text);

}  // namespace divitor::config
