// The one error model: every exception surf4 throws is a surf4::Error, and its category (not
// its type) decides what the program does with it, so a new kind of failure needs no new
// catch clause and no re-wrap at its call sites (docs/DESIGN.md §9, §10).
#pragma once

#include <stdexcept>
#include <string>

namespace surf4 {

enum class ErrorCategory {
  Usage,     // bad usage or input that the user can fix: exit status 2
  System,    // the machine failed (I/O, a full disk, resources): exit status 1
  Internal,  // a bug in surf4 (a broken invariant): exit status 1, and the message says so
};

class Error : public std::runtime_error {
 public:
  Error(ErrorCategory category, const std::string& what) : std::runtime_error(what), category_(category) {}
  ErrorCategory category() const noexcept { return category_; }

 private:
  ErrorCategory category_;
};

// The exit status of the program for a failure of this category.
constexpr int exit_status(ErrorCategory c) noexcept { return c == ErrorCategory::Usage ? 2 : 1; }

// What the program prints before the message: nothing for the user's own mistakes (the message
// says what to change), "error: " for the machine's, and a plea to report it for a bug.
constexpr const char* message_prefix(ErrorCategory c) noexcept {
  switch (c) {
    case ErrorCategory::Usage: return "";
    case ErrorCategory::System: return "error: ";
    case ErrorCategory::Internal: return "internal error (a bug in surf4; please report it): ";
  }
  return "error: ";
}

// A failure of the user's making without a more specific type (command-line values that do
// not go together, an input that names nothing...).
class UsageError : public Error {
 public:
  explicit UsageError(const std::string& what) : Error(ErrorCategory::Usage, what) {}
};

// The machine failed: a resource, a system call, a program that would not run.
class SystemError : public Error {
 public:
  explicit SystemError(const std::string& what) : Error(ErrorCategory::System, what) {}
};

// A broken invariant: surf4's bug, never the user's.
class InternalError : public Error {
 public:
  explicit InternalError(const std::string& what) : Error(ErrorCategory::Internal, what) {}
};

}  // namespace surf4
