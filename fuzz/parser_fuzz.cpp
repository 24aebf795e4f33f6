// libFuzzer target for the expression front end: any bytes go to compile_map; a rejection
// must be an ExprError, and an accepted map must give a well-formed tape that evaluates.
// With SURF4_FUZZ_CHECK_INTERVALS it also checks interval enclosures against point values.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "core/expr/compile.h"
#include "fuzz/fuzz_tape_checks.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  constexpr const char* kTarget = "parser_fuzz";
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  surf4::Tape tape;
  try {
    tape = surf4::compile_map(text, 4);
  } catch (const surf4::ExprError& e) {
    surf4_fuzz::check_rejection(kTarget, e, size);
    return 0;
  }
  surf4_fuzz::check_tape(kTarget, tape);
  (void)tape.to_string();
  surf4_fuzz::check_evaluators(kTarget, tape);
  return 0;
}
