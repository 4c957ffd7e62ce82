/* SPDX-License-Identifier: MIT */
#pragma once
// What every ct_* function does at the border: keep the thread's last error, turn a core
// Status into a ct_status, and make sure no exception ever reaches the host.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <new>
#include <string>

#include "cinetrack/cinetrack.h"
#include "sdk/core/Status.h"

namespace cinetrack::capi {

void setLastError(std::string message);
void clearLastError();

ct_status fail(ct_status status, std::string message);
ct_status fromStatus(const Status& status);

// Runs body (returning ct_status) with every exception turned into a status.
template <typename Body>
ct_status guarded(const char* function, Body&& body) noexcept {
  try {
    return body();
  } catch (const std::bad_alloc&) {
    return fail(CT_ERROR_OUT_OF_MEMORY, std::string(function) + ": out of memory");
  } catch (const std::exception& e) {
    return fail(CT_ERROR_INTERNAL, std::string(function) + ": internal error: " + e.what());
  } catch (...) {
    return fail(CT_ERROR_INTERNAL, std::string(function) + ": internal error");
  }
}

// Checks shared by all entry points; each returns CT_OK or the error it recorded.
inline ct_status requireNotNull(const void* p, const char* name) {
  if (p) return CT_OK;
  return fail(CT_ERROR_INVALID_ARGUMENT, std::string(name) + ": NULL");
}

// A count that must lie in 1..max.
inline ct_status requireCount(uint32_t count, uint32_t max, const char* name) {
  if (count != 0 && count <= max) return CT_OK;
  return fail(CT_ERROR_INVALID_ARGUMENT, std::string(name) + ": " + std::to_string(count) +
                                             " is not in 1.." + std::to_string(max));
}

inline ct_status requireStructSize(uint32_t given, size_t minimum, const char* name) {
  if (given >= minimum) return CT_OK;
  return fail(CT_ERROR_INVALID_ARGUMENT,
              std::string(name) + ".struct_size: " + std::to_string(given) +
                  " is smaller than the minimum " + std::to_string(minimum));
}

// Structs of the ABI grow by appending fields. A caller built against an older header
// passes a smaller struct_size: read what it has (the rest keeps the zero defaults), write
// back only what it has room for. firstVersionSize is the struct's size in 0.1.0, the
// smallest any caller can pass.
template <typename T>
ct_status readVersioned(const T* in, size_t firstVersionSize, const char* name, T& out) {
  if (ct_status s = requireNotNull(in, name); s != CT_OK) return s;
  if (ct_status s = requireStructSize(in->struct_size, firstVersionSize, name); s != CT_OK)
    return s;
  std::memset(&out, 0, sizeof out);
  std::memcpy(&out, in, std::min<size_t>(in->struct_size, sizeof(T)));
  out.struct_size = sizeof(T);
  return CT_OK;
}

template <typename T>
ct_status checkOutput(const T* out, size_t firstVersionSize, const char* name) {
  if (ct_status s = requireNotNull(out, name); s != CT_OK) return s;
  return requireStructSize(out->struct_size, firstVersionSize, name);
}

template <typename T>
void writeVersioned(const T& value, T* out) {
  const uint32_t callerSize = out->struct_size;
  std::memcpy(out, &value, std::min<size_t>(callerSize, sizeof(T)));
  out->struct_size = callerSize;
}

// Enum arguments arrive from C as any 32-bit value; reading one outside the enum's
// values through the enum type is undefined in C++, so they are inspected as integers.
// Taken by reference: copying the argument would already be such a read.
template <typename Enum>
int32_t enumValue(const Enum& value) {
  static_assert(sizeof(Enum) == sizeof(int32_t), "ABI enums are 32-bit");
  int32_t raw;
  std::memcpy(&raw, &value, sizeof raw);
  return raw;
}

// Sizes of the structs in the first version of the ABI (0.1.0).
constexpr size_t kContextDescSizeV0_1 = 32;
constexpr size_t kJobSystemSizeV0_3 = sizeof(ct_job_system);
constexpr size_t kTargetStateSizeV0_1 = 88;
constexpr size_t kCameraPoseSizeV0_1 = 96;
constexpr size_t kTrackerStatsSizeV0_1 = 208;
constexpr size_t kPlanInfoSizeV0_1 = 72;
// ct_look_input's first version.
constexpr size_t kLookInputFirstSize = 32;
// ct_debug_draw's first version (after 0.2.0): 216 bytes with 64-bit pointers.
constexpr size_t kDebugDrawFirstSize = 8 + 4 * sizeof(void*) + 32 + 17 * sizeof(double) + 8;

}  // namespace cinetrack::capi
