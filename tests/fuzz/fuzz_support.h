#pragma once
// What every fuzz target treats as a bug besides crashes and sanitizer reports: an exception
// that is not one of the project's errors, or one with the "internal error" exit code (70),
// which the command reports as a bug. Either stops the fuzzer with the message on stderr.

#include <cstdio>
#include <cstdlib>
#include <exception>

#include "quadlasso/core/errors.h"

namespace quadlasso::fuzz {

[[noreturn]] inline void bug(const char* what, const char* detail = "") {
  std::fprintf(stderr, "fuzz target: BUG: %s %s\n", what, detail);
  std::abort();
}

//! Checks an error a refused input gave: a user error (exit code 1..69), never an internal one.
inline void expect_user_error(const Error& e) {
  if (e.code() == ExitCode::internal || e.code() == ExitCode::ok) bug("an internal error:", e.what());
}

//! Runs `f`; a project error with a user exit code is an accepted refusal (returns false),
//! anything else thrown is a bug. Returns true when `f` returned normally.
template <class F>
bool refused_or_done(F&& f) {
  try {
    f();
    return true;
  } catch (const Error& e) {
    expect_user_error(e);
  } catch (const std::exception& e) {
    bug("an exception that is not a quadlasso::Error:", e.what());
  } catch (...) {
    bug("an exception that is not a std::exception");
  }
  return false;
}

}  // namespace quadlasso::fuzz
