// What the surgeon is shown of the other processes: a death while the process is restarted,
// its return for the hold after, down for good for ever; several at once, each its last notice.
#include "hubot/execution/process_alarms.hpp"

#include <gtest/gtest.h>

using hubot::execution::ProcessAlarms;

TEST(ProcessAlarms, ADeathShowsUntilTheProcessRunsAgainAndItsReturnForTheHold) {
  ProcessAlarms a(10.0);
  EXPECT_FALSE(a.update(0.0));
  EXPECT_EQ(a.text(), "");
  a.note(ProcessAlarms::Kind::kDied, "console/slow",
         "console/slow died (killed by signal 9 (Killed)): restarting it (restart 1 of 5)", 1.0);
  EXPECT_TRUE(a.update(1.0));
  EXPECT_EQ(
      a.text(),
      "ALARM: console/slow died (killed by signal 9 (Killed)): restarting it (restart 1 of 5)");
  EXPECT_FALSE(a.update(100.0)) << "a death holds until the process runs again";
  a.note(ProcessAlarms::Kind::kBack, "console/slow",
         "console/slow runs again (restart 1 of 5, after it died: killed by signal 9 (Killed))",
         101.0);
  EXPECT_TRUE(a.update(101.0));
  EXPECT_EQ(a.text(),
            "ALARM: console/slow runs again (restart 1 of 5, after it died: killed by signal 9 "
            "(Killed))");
  EXPECT_FALSE(a.update(111.0)) << "shown for the hold";
  EXPECT_TRUE(a.update(111.5));
  EXPECT_EQ(a.text(), "");
}

TEST(ProcessAlarms, DownForGoodHoldsForEverBesideTheOthers) {
  ProcessAlarms a(10.0);
  a.note(ProcessAlarms::Kind::kDown, "console/slow",
         "console/slow died (exit 3) after 5 restarts: not restarted", 0.0);
  a.note(ProcessAlarms::Kind::kDied, "console/aux",
         "console/aux died (exit 1): restarting it (restart 1 of 2)", 1.0);
  EXPECT_TRUE(a.update(1.0));
  EXPECT_EQ(a.text(),
            "ALARM: console/aux died (exit 1): restarting it (restart 1 of 2); console/slow died "
            "(exit 3) after 5 restarts: not restarted");
  a.note(ProcessAlarms::Kind::kBack, "console/aux", "console/aux runs again", 2.0);
  a.update(2.0);
  EXPECT_TRUE(a.update(1e6));
  EXPECT_EQ(a.text(), "ALARM: console/slow died (exit 3) after 5 restarts: not restarted");
}
