// SPDX-License-Identifier: MIT
// The worker pools (sdk/threads): how work is split, that every task and job runs exactly
// once, that the budget bounds the threads, and that errors come back to the caller.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include "sdk/threads/HostJobPool.h"
#include "sdk/threads/TbbWorkerPool.h"

namespace cinetrack {
namespace {

TEST(WorkerPool, SplitsItemsIntoFourTasksPerThreadInContiguousShares) {
  TbbWorkerPool pool(2);
  EXPECT_EQ(tasksFor(pool, 2400), 8u);
  EXPECT_EQ(tasksFor(pool, 5), 5u);  // never more tasks than items
  // 10 items over 4 tasks: floor(10 t / 4) .. floor(10 (t + 1) / 4).
  const size_t expected[4][2] = {{0, 2}, {2, 5}, {5, 7}, {7, 10}};
  for (uint32_t t = 0; t < 4; ++t) {
    const TaskItems items = itemsOfTask(t, 4, 10);
    EXPECT_EQ(items.first, expected[t][0]) << t;
    EXPECT_EQ(items.last, expected[t][1]) << t;
  }
}

TEST(WorkerPool, TbbRunsEveryTaskOnceOnAtMostItsBudgetOfThreads) {
  for (int budget : {1, 2}) {
    TbbWorkerPool pool(budget);
    std::vector<std::atomic<int>> runs(1000);
    std::mutex mutex;
    std::set<std::thread::id> threads;
    pool.parallelFor(1000, [&](uint32_t i) {
      runs[i].fetch_add(1);
      std::lock_guard<std::mutex> lock(mutex);
      threads.insert(std::this_thread::get_id());
    });
    for (const auto& r : runs) ASSERT_EQ(r.load(), 1);
    EXPECT_LE(threads.size(), static_cast<size_t>(budget)) << "budget " << budget;
    if (budget == 1) {
      EXPECT_TRUE(threads.count(std::this_thread::get_id()));
    }
  }
}

TEST(WorkerPool, TbbStartsItsPlanThreadOnlyForBackgroundJobsAndRunsThemInOrder) {
  std::vector<int> order;
  {
    TbbWorkerPool pool(2);
    pool.parallelFor(16, [](uint32_t) {});
    pool.runConfined([] {});
    EXPECT_FALSE(pool.planThreadStarted());
    std::mutex mutex;
    for (int j = 0; j < 5; ++j)
      pool.submit(
          [&, j] {
            std::this_thread::sleep_for(std::chrono::milliseconds(2));
            std::lock_guard<std::mutex> lock(mutex);
            order.push_back(j);
          },
          PlanThreadPriority::Normal);
    EXPECT_TRUE(pool.planThreadStarted());
  }  // the destructor waits for all five
  EXPECT_EQ(order, (std::vector<int>{0, 1, 2, 3, 4}));
}

TEST(WorkerPool, TbbPassesATasksExceptionToTheCaller) {
  TbbWorkerPool pool(2);
  EXPECT_THROW(pool.parallelFor(8,
                                [](uint32_t i) {
                                  if (i == 5) throw std::runtime_error("task 5");
                                }),
               std::runtime_error);
}

// A job system that runs tasks in index order on the calling thread and jobs on a thread
// of its own per job: enough to check what HostJobPool hands over.
struct SerialHost {
  std::atomic<int> batches{0};
  std::vector<std::thread> jobThreads;
  static void runTasks(void* user, HostJobSystem::TaskFn task, void* data, uint32_t count) {
    static_cast<SerialHost*>(user)->batches.fetch_add(1);
    for (uint32_t i = 0; i < count; ++i) task(data, i);
  }
  static void startJob(void* user, HostJobSystem::JobFn job, void* data) {
    static_cast<SerialHost*>(user)->jobThreads.emplace_back([job, data] { job(data); });
  }
  HostJobSystem jobs() {
    HostJobSystem j;
    j.runTasks = &runTasks;
    j.startJob = &startJob;
    j.user = this;
    j.concurrency = 3;
    return j;
  }
  ~SerialHost() {
    for (std::thread& t : jobThreads) t.join();
  }
};

TEST(WorkerPool, HostJobsRunEveryTaskAndJobThroughTheHostsFunctions) {
  SerialHost host;
  std::atomic<int> jobsDone{0};
  std::vector<uint32_t> seen;
  {
    HostJobPool pool(host.jobs());
    EXPECT_EQ(pool.concurrency(), 3);
    pool.parallelFor(6, [&](uint32_t i) { seen.push_back(i); });
    pool.parallelFor(0, [&](uint32_t) { ADD_FAILURE() << "no task for count 0"; });
    for (int j = 0; j < 3; ++j)
      pool.submit(
          [&] {
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
            jobsDone.fetch_add(1);
          },
          PlanThreadPriority::Low);
  }  // the destructor waits for the three jobs
  EXPECT_EQ(jobsDone.load(), 3);
  EXPECT_EQ(host.batches.load(), 1);
  EXPECT_EQ(seen, (std::vector<uint32_t>{0, 1, 2, 3, 4, 5}));
}

TEST(WorkerPool, HostJobsRethrowATasksExceptionAfterTheBatch) {
  SerialHost host;
  HostJobPool pool(host.jobs());
  int ran = 0;
  EXPECT_THROW(pool.parallelFor(4,
                                [&](uint32_t i) {
                                  ++ran;
                                  if (i == 1) throw std::runtime_error("task 1");
                                }),
               std::runtime_error);
  EXPECT_EQ(ran, 4) << "the host's batch runs to its end; the exception never crosses it";
}

}  // namespace
}  // namespace cinetrack
