/* SPDX-License-Identifier: MIT */
/* Enum arguments as a C host passes them: any 32-bit value. In C++ even holding a value
 * outside an enum's range in an enum-typed variable is undefined, so the call-sequence
 * target passes its raw values through these C functions, exactly as a C caller would. */
#include "cinetrack/cinetrack.h"

ct_status ct_fuzz_set_predictor_raw(ct_tracker tracker, int32_t predictor);
const char* ct_fuzz_status_name_raw(int32_t status);

ct_status ct_fuzz_set_predictor_raw(ct_tracker tracker, int32_t predictor) {
  return ct_tracker_set_predictor(tracker, (ct_predictor_kind)predictor);
}

const char* ct_fuzz_status_name_raw(int32_t status) {
  return ct_status_name((ct_status)status);
}
