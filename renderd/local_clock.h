#pragma once
// The local time of day the schedule is checked against. Tests inject it: when
// DIVITOR_FAKE_CLOCK_FILE names a file holding "HH:MM", that is the time (re-read at
// each call, so a test can move the clock while the daemon runs).
namespace divitor::renderd {

int localMinuteOfDay();  // 0..1439

}  // namespace divitor::renderd
