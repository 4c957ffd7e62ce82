#pragma once
// What every ct_* function does at the border: keep the thread's last error, turn a core
// Status into a ct_status, and make sure no exception ever reaches the host.

#include <cmath>
#include <cstdint>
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

inline ct_status requireStructSize(uint32_t given, size_t minimum, const char* name) {
  if (given >= minimum) return CT_OK;
  return fail(CT_ERROR_INVALID_ARGUMENT, std::string(name) + ".struct_size: " + std::to_string(given) +
                                             " is smaller than the minimum " + std::to_string(minimum));
}

}  // namespace cinetrack::capi
