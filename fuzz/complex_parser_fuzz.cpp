// libFuzzer target for complex input: any bytes go to compile_complex_value; a rejection must
// be an ExprError, and an accepted expression must give a well-formed tape of (Re, Im) that
// evaluates. With SURF4_FUZZ_CHECK_INTERVALS it also checks enclosures against point values.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "core/expr/complex.h"
#include "fuzz/fuzz_tape_checks.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  constexpr const char* kTarget = "complex_parser_fuzz";
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  surf4::Tape tape;
  try {
    tape = surf4::compile_complex_value(text);
  } catch (const surf4::ExprError& e) {
    surf4_fuzz::check_rejection(kTarget, e, size);
    return 0;
  }
  surf4_fuzz::check_tape(kTarget, tape);
  if (tape.num_outputs() != 2) surf4_fuzz::fail(kTarget, "a complex value is not two real components");
  (void)tape.to_string();
  surf4_fuzz::check_evaluators(kTarget, tape);
  return 0;
}
