#include "capi/src/ApiBoundary.h"

namespace cinetrack::capi {
namespace {
thread_local std::string tLastError;
}

void setLastError(std::string message) { tLastError = std::move(message); }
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
