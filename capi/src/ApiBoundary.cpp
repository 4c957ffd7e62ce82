// SPDX-License-Identifier: MIT
#include "capi/src/ApiBoundary.h"

namespace cinetrack::capi {
namespace {
thread_local std::string tLastError;
}

// A message names the argument and the rule; the values it quotes are abbreviated where
// they are made, and this bound catches any that is not.
constexpr size_t kMessageLimit = 1024;

void setLastError(std::string message) {
  tLastError = message.size() <= kMessageLimit ? std::move(message) : abbreviated(message, kMessageLimit);
}
void clearLastError() { tLastError.clear(); }

ct_status fail(ct_status status, std::string message) {
  setLastError(std::move(message));
  return status;
}

ct_status fromStatus(const Status& status) {
  if (status.isOk()) return CT_OK;
  return fail(static_cast<ct_status>(static_cast<int>(status.code())), status.message());
}

}  // namespace cinetrack::capi

extern "C" const char* ct_last_error_message(void) {
  return cinetrack::capi::tLastError.c_str();
}
