// SPDX-License-Identifier: MIT
// ct_version, ct_status_name and the ct_context_* entry points.
#include <cstddef>
#include <cstring>

#include "capi/src/ApiBoundary.h"
#include "capi/src/BackendFactory.h"
#include "capi/src/Handles.h"
#include "sdk/threads/HostJobPool.h"
#include "sdk/threads/TbbWorkerPool.h"

using namespace cinetrack;
using namespace cinetrack::capi;

static_assert((sizeof(ct_context_desc) == 48 &&
               offsetof(ct_context_desc, scene_memory_limit_bytes) == kContextDescSizeV0_1 &&
               offsetof(ct_context_desc, job_system) == 40) ||
                  sizeof(void*) != 8,
              "ct_context_desc changed size: update the first-version sizes only when appending");

namespace {

// A size that ends inside a field is no version of the struct.
ct_status checkEndsOnAField(const ct_context_desc& given) {
  const size_t fields[][2] = {
      {offsetof(ct_context_desc, scene_memory_limit_bytes), sizeof(uint64_t)},
      {offsetof(ct_context_desc, job_system), sizeof(void*)}};
  const char* names[] = {"scene_memory_limit_bytes", "job_system"};
  for (size_t i = 0; i < 2; ++i)
    if (given.struct_size > fields[i][0] && given.struct_size < fields[i][0] + fields[i][1])
      return fail(
          CT_ERROR_INVALID_ARGUMENT,
          "desc.struct_size: " + std::to_string(given.struct_size) + " ends inside " + names[i]);
  return CT_OK;
}

ct_status readJobSystem(const ct_job_system* given, HostJobSystem& out) {
  if (given->struct_size < kJobSystemSizeV0_3)
    return fail(CT_ERROR_INVALID_ARGUMENT,
                "desc.job_system.struct_size: " + std::to_string(given->struct_size) +
                    " is below " + std::to_string(kJobSystemSizeV0_3));
  if (ct_status s =
          requireCount(given->concurrency, CT_MAX_WORKER_THREADS, "desc.job_system.concurrency");
      s != CT_OK)
    return s;
  if (!given->run_tasks) return fail(CT_ERROR_INVALID_ARGUMENT, "desc.job_system.run_tasks: NULL");
  if (!given->start_job) return fail(CT_ERROR_INVALID_ARGUMENT, "desc.job_system.start_job: NULL");
  out.runTasks = given->run_tasks;
  out.startJob = given->start_job;
  out.user = given->user_data;
  out.concurrency = static_cast<int>(given->concurrency);
  return CT_OK;
}

// The context's pool: the host's job system, or cinetrack's own threads.
ct_status workerPoolFor(const ct_context_desc& d, WorkerPoolPtr& out) {
  if (d.job_system) {
    HostJobSystem jobs;
    if (ct_status s = readJobSystem(d.job_system, jobs); s != CT_OK) return s;
    out = std::make_shared<HostJobPool>(jobs);
    return CT_OK;
  }
  const uint32_t threads = d.worker_threads ? d.worker_threads : CT_DEFAULT_WORKER_THREADS;
  out = std::make_shared<TbbWorkerPool>(static_cast<int>(threads));
  return CT_OK;
}

}  // namespace

extern "C" {

uint32_t ct_version(void) {
  return CT_VERSION;
}

const char* ct_status_name(ct_status status) {
  switch (status) {
    case CT_OK:
      return "CT_OK";
    case CT_ERROR_INVALID_ARGUMENT:
      return "CT_ERROR_INVALID_ARGUMENT";
    case CT_ERROR_NOT_FOUND:
      return "CT_ERROR_NOT_FOUND";
    case CT_ERROR_OUT_OF_MEMORY:
      return "CT_ERROR_OUT_OF_MEMORY";
    case CT_ERROR_BACKEND_UNAVAILABLE:
      return "CT_ERROR_BACKEND_UNAVAILABLE";
    case CT_ERROR_DEVICE_LOST:
      return "CT_ERROR_DEVICE_LOST";
    case CT_ERROR_INVALID_STATE:
      return "CT_ERROR_INVALID_STATE";
    case CT_ERROR_INTERNAL:
      return "CT_ERROR_INTERNAL";
    default:
      return "CT_UNKNOWN_STATUS";
  }
}

ct_status ct_context_create(const ct_context_desc* desc, ct_context* out_context) {
  return guarded("ct_context_create", [&]() -> ct_status {
    if (ct_status s = requireNotNull(out_context, "out_context"); s != CT_OK) return s;
    ct_context_desc d{};
    d.struct_size = sizeof d;
    if (desc) {
      if (ct_status s = readVersioned(desc, kContextDescSizeV0_1, "desc", d); s != CT_OK) return s;
      if (ct_status s = checkEndsOnAField(*desc); s != CT_OK) return s;
    }
    if (d.worker_threads > CT_MAX_WORKER_THREADS)
      return fail(CT_ERROR_INVALID_ARGUMENT,
                  "desc.worker_threads: " + std::to_string(d.worker_threads) +
                      " is above the maximum " + std::to_string(CT_MAX_WORKER_THREADS));
    WorkerPoolPtr pool;
    if (ct_status s = workerPoolFor(d, pool); s != CT_OK) return s;
    auto choice = chooseBackend(d.backend);
    if (!choice) return fromStatus(choice.status());

    auto context = std::make_unique<ct_context_t>();
    context->backend = choice.value().kind;
    context->workerPool = std::move(pool);
    context->logCallback = d.log_callback;
    context->logUserData = d.log_user_data;
    context->sceneMemoryLimitBytes = d.scene_memory_limit_bytes;
    context->backendDevice = std::move(choice.value().device);
    context->log(CT_LOG_INFO, "cinetrack: " + choice.value().reason);
    *out_context = context.release();
    return CT_OK;
  });
}

ct_status ct_context_backend(ct_context context, ct_backend_kind* out_kind) {
  return guarded("ct_context_backend", [&]() -> ct_status {
    if (ct_status s = requireNotNull(context, "context"); s != CT_OK) return s;
    if (ct_status s = requireNotNull(out_kind, "out_kind"); s != CT_OK) return s;
    *out_kind = context->backend;
    return CT_OK;
  });
}

void ct_context_destroy(ct_context context) {
  if (!context) return;
  const int scenes = context->liveScenes.load();
  const int trackers = context->liveTrackers.load();
  if (scenes > 0 || trackers > 0) {
    // The report must never be what fails: a host's cleanup path calls this.
    try {
      context->log(CT_LOG_WARNING, "ct_context_destroy: the context still owns " +
                                       std::to_string(scenes) + " scene(s) and " +
                                       std::to_string(trackers) +
                                       " tracker(s); they keep working until destroyed");
    } catch (...) {
    }
  }
  context->release();
}

}  // extern "C"
