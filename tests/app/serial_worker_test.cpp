#include "app/serial_worker.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <future>
#include <stdexcept>
#include <thread>
#include <vector>

using breathcam::app::SerialWorker;

TEST(SerialWorker, RunsEveryJobInTheOrderPosted) {
  std::vector<int> done;  // only the worker's thread writes it before drain()
  SerialWorker w;
  for (int i = 0; i < 1000; ++i) w.post([&done, i] { done.push_back(i); });
  w.drain();
  ASSERT_EQ(done.size(), 1000u);
  for (int i = 0; i < 1000; ++i) EXPECT_EQ(done[i], i);
  w.post([&done] { done.push_back(-1); });  // usable again after a drain
  w.drain();
  EXPECT_EQ(done.back(), -1);
}

// post() returns while a job is still running: the job here cannot end until
// the poster has posted again (it would otherwise give up after 30 s).
TEST(SerialWorker, PostDoesNotWaitForTheRunningJob) {
  std::promise<void> posted;
  std::future<void> posted_f = posted.get_future();
  std::atomic<bool> waited_out{false}, second_ran{false};
  SerialWorker w;
  w.post([&] {
    waited_out = posted_f.wait_for(std::chrono::seconds(30)) != std::future_status::ready;
  });
  w.post([&] { second_ran = true; });
  posted.set_value();
  w.drain();
  EXPECT_FALSE(waited_out);
  EXPECT_TRUE(second_ran);
}

TEST(SerialWorker, AFailedJobStopsTheRestAndIsRethrown) {
  std::atomic<int> ran{0};
  SerialWorker w;
  w.post([&] { ++ran; });
  w.post([] { throw std::runtime_error("events.jsonl: disk full"); });
  w.post([&] { ++ran; });
  try {
    w.drain();
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "events.jsonl: disk full");
  }
  EXPECT_EQ(ran, 1);  // the job before the failure ran, the one after it did not
  EXPECT_THROW(w.post([&] { ++ran; }), std::runtime_error);  // still failed
  EXPECT_EQ(ran, 1);
}

// (What a monitor that stops on an error does: the frames' thread throws, and
// the analysis still queued is not run.)
TEST(SerialWorker, DestroyedWithoutDrainDropsTheQueuedJobs) {
  std::atomic<int> ran{0};
  std::promise<void> release;
  std::shared_future<void> released = release.get_future().share();
  // Releases the first job well after the worker's destructor has begun.
  std::thread releaser([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    release.set_value();
  });
  std::promise<void> started;
  {
    SerialWorker w;
    w.post([&, released] {
      started.set_value();
      released.wait();
      ++ran;
    });
    for (int i = 0; i < 10; ++i) w.post([&] { ran += 100; });
    started.get_future().wait();  // the first job runs; the others are queued
  }
  releaser.join();
  EXPECT_EQ(ran, 1);  // the running job finished, the queued ones were dropped
}
