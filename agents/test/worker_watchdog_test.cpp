#include <cmath>

#include <gtest/gtest.h>

#include "mrtmp/agents/agent_worker.h"

namespace mrtmp::agents {
namespace {

// Checks every 10 ms from `from` to `to` (s); the first silence over the timeout, if any.
std::optional<double> CheckEvery10ms(WorkerWatchdog& dog, double from, double to) {
  for (long k = std::lround(from * 100); k <= std::lround(to * 100); ++k) {
    if (auto silence = dog.Check(k / 100.0)) return silence;
  }
  return std::nullopt;
}

TEST(WorkerWatchdogTest, AWorkerSilentPastTheTimeoutIsCaught) {
  WorkerWatchdog dog(2.0);
  dog.Pulse(0);
  const auto silence = CheckEvery10ms(dog, 0, 3);
  ASSERT_TRUE(silence);
  EXPECT_GT(*silence, 2.0);
  EXPECT_LT(*silence, 2.05);
  EXPECT_GT(dog.longest_silence(), 2.0);
}

TEST(WorkerWatchdogTest, AWorkerThatPulsesIsNeverCaught) {
  WorkerWatchdog dog(2.0);
  for (int k = 0; k < 1000; ++k) {
    if (k % 150 == 0) dog.Pulse(k / 100.0);  // every 1.5 s
    ASSERT_FALSE(dog.Check(k / 100.0)) << "at " << k / 100.0 << " s";
  }
  EXPECT_GT(dog.longest_silence(), 1.4);
  EXPECT_LE(dog.longest_silence(), 1.5 + 1e-6);
}

TEST(WorkerWatchdogTest, ALoopThatStoodStillCountsTheSilenceAfresh) {
  WorkerWatchdog dog(2.0);
  dog.Pulse(0);
  ASSERT_FALSE(CheckEvery10ms(dog, 0, 1));
  // The whole process was stopped for 60 s (SIGSTOP): the worker could not pulse either.
  ASSERT_FALSE(CheckEvery10ms(dog, 61, 62.9));
  EXPECT_TRUE(CheckEvery10ms(dog, 63, 64));
}

TEST(WorkerWatchdogTest, TheFirstCheckStartsTheCount) {
  // Never pulsed, and first checked 0.5 s in, within the loop gap of the clock's start:
  // the silence counts from that check, not from 0.
  WorkerWatchdog dog(0.3);
  EXPECT_FALSE(CheckEvery10ms(dog, 0.5, 0.79));
  EXPECT_TRUE(CheckEvery10ms(dog, 0.8, 0.9));
}

TEST(WorkerWatchdogTest, ATimeoutOfZeroNeverFires) {
  WorkerWatchdog dog(0);
  dog.Pulse(0);
  EXPECT_FALSE(CheckEvery10ms(dog, 0, 100));
  EXPECT_GT(dog.longest_silence(), 99);
}

}  // namespace
}  // namespace mrtmp::agents
