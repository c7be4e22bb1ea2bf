// Stop signals (stop_signal.h): taken by a thread of their own, never by a thread that computes; the
// default action until a job installs the stop handling; children start with nothing blocked. Each
// test runs in a child process of its own (gtest's death tests), since the routing is for the process.
#include <gtest/gtest.h>
#include <pthread.h>
#include <unistd.h>

#include <csignal>
#include <string>
#include <thread>

#include "auvlab/common/process.h"
#include "auvlab/common/stop_signal.h"
#include "test_support.h"

namespace {

bool blocksStopSignals() {
  sigset_t mask;
  pthread_sigmask(SIG_BLOCK, nullptr, &mask);
  return sigismember(&mask, SIGTERM) == 1 && sigismember(&mask, SIGINT) == 1;
}

TEST(StopSignalsDeathTest, RoutedButNotInstalledTheyEndTheProcessAsByDefault) {
  EXPECT_EXIT(
      {
        auvlab::takeStopSignalsOnOwnThread();
        ::kill(::getpid(), SIGINT);
        ::sleep(10);
        std::_Exit(0);
      },
      ::testing::KilledBySignal(SIGINT), "");
}

TEST(StopSignalsDeathTest, InstalledTheyAreTakenByTheirOwnThreadAsAStopRequest) {
  EXPECT_EXIT(
      {
        auvlab::installStopSignalHandlers();
        bool worker_blocks = false;
        std::thread([&] { worker_blocks = blocksStopSignals(); }).join();
        if (!blocksStopSignals() || !worker_blocks) std::_Exit(3);
        if (auvlab::stopRequested()) std::_Exit(4);
        for (int i = 0; i < 100; ++i) ::kill(::getpid(), SIGTERM);  // further signals change nothing
        if (!auvlab::test::waitUntil([] { return auvlab::stopRequested(); }, 10)) std::_Exit(5);
        std::_Exit(auvlab::stopSignal() == SIGTERM ? 0 : 6);
      },
      ::testing::ExitedWithCode(0), "");
}

TEST(StopSignalsDeathTest, AHangupIsAStopRequestUnlessIgnoredAtTheStartAsNohupDoes) {
  EXPECT_EXIT(
      {
        auvlab::installStopSignalHandlers();
        ::kill(::getpid(), SIGHUP);
        if (!auvlab::test::waitUntil([] { return auvlab::stopRequested(); }, 10)) std::_Exit(3);
        std::_Exit(auvlab::stopSignal() == SIGHUP ? 0 : 4);
      },
      ::testing::ExitedWithCode(0), "");
  EXPECT_EXIT(
      {
        std::signal(SIGHUP, SIG_IGN);  // as `nohup` starts a process
        auvlab::installStopSignalHandlers();
        ::kill(::getpid(), SIGHUP);
        ::usleep(300000);
        std::_Exit(auvlab::stopRequested() ? 3 : 0);
      },
      ::testing::ExitedWithCode(0), "");
}

TEST(StopSignalsDeathTest, ChildrenStartWithNoSignalBlocked) {
  EXPECT_EXIT(
      {
        auvlab::installStopSignalHandlers();
        const auto listed = auvlab::runCommand({"grep", "^SigBlk:", "/proc/self/status"});
        if (listed.out != "SigBlk:\t0000000000000000\n") std::_Exit(3);
        // A child that signals itself ends by it, as it would from a shell.
        std::_Exit(auvlab::runAttached({"sh", "-c", "kill -TERM $$; sleep 10"}) == 128 + SIGTERM ? 0 : 4);
      },
      ::testing::ExitedWithCode(0), "");
}

TEST(Process, RunAttachedPassesTheEnvironmentWithTheGivenNamesReplaced) {
  ::setenv("AUVLAB_TEST_KEPT", "kept", 1);
  ::setenv("AUVLAB_TEST_SET", "old", 1);
  EXPECT_EQ(auvlab::runAttached({"sh", "-c", "test \"$AUVLAB_TEST_KEPT/$AUVLAB_TEST_SET\" = kept/new"},
                                {"AUVLAB_TEST_SET=new"}),
            0);
  EXPECT_EQ(auvlab::runAttached({"sh", "-c", "exit 7"}), 7);
  EXPECT_THROW(auvlab::runAttached({"auvlab-no-such-program"}), std::runtime_error);
}

}  // namespace
