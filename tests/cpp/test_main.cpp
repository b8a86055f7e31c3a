// GoogleTest main of urbanflight_tests. With URBANFLIGHT_FP_TRAPS=1 in the environment
// it first enables floating-point traps (glibc feenableexcept: FE_INVALID, FE_DIVBYZERO,
// FE_OVERFLOW), so any invalid operation (0/0, inf - inf, an ordered comparison with NaN,
// sqrt of a negative), division by zero or overflow in the code under test raises SIGFPE
// and fails that test, instead of a NaN/inf that a later step may mask. ctest runs every
// test a second time this way (the fptraps.* entries; docs/fuzzing.md, "Floating-point traps").
// Where the traps cannot be enabled (feenableexcept fails: many aarch64 cores and qemu-user
// do not implement trapping), the run is a skip, not a failure and not a silent untrapped
// pass: main exits with kSkipExitCode before running any test, which ctest's
// SKIP_RETURN_CODE of the fptraps.* entries reports as "Skipped".
#include <gtest/gtest.h>

#include <cfenv>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace {

// The exit code of a run whose traps were requested but are unsupported (the automake
// convention for a skipped test; tests/cpp/CMakeLists.txt sets it as SKIP_RETURN_CODE).
constexpr int kSkipExitCode = 77;

#if defined(__GLIBC__) && (defined(__x86_64__) || defined(__aarch64__))
constexpr int kTraps = FE_INVALID | FE_DIVBYZERO | FE_OVERFLOW;

// The tests that raise an FP exception on purpose run with the traps off (and only they):
//  * FastMath.AcosMatchesLibm checks acos outside [-1, 1] returns NaN, which raises
//    FE_INVALID by definition (a domain error, in libm as in fast::acos);
//  * PowerProfile.OverflowingKinematicsAreANumericalErrorNotInfinity feeds |v| = 1e160 m/s
//    to check that the overflow of |v|^2 is reported as kNumerical.
// Every other test, including those feeding NaN / inf to check a rejection, runs trapped:
// validation tests std::isfinite before any arithmetic or ordered comparison.
constexpr const char* kUntrapped[] = {
    "FastMath.AcosMatchesLibm",
    "PowerProfile.OverflowingKinematicsAreANumericalErrorNotInfinity",
};

class TrapToggle : public ::testing::EmptyTestEventListener {
  static bool untrapped(const ::testing::TestInfo& t) {
    const std::string name = std::string(t.test_suite_name()) + "." + t.name();
    for (const char* u : kUntrapped)
      if (name == u) return true;
    return false;
  }
  void OnTestStart(const ::testing::TestInfo& t) override {
    if (untrapped(t)) {
      fedisableexcept(kTraps);
      std::printf("[fp-traps] %s.%s runs untrapped (raises an FP exception on purpose)\n",
                  t.test_suite_name(), t.name());
    }
  }
  void OnTestEnd(const ::testing::TestInfo& t) override {
    if (untrapped(t)) {
      std::feclearexcept(FE_ALL_EXCEPT);
      feenableexcept(kTraps);
    }
  }
};
#endif

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  const char* traps = std::getenv("URBANFLIGHT_FP_TRAPS");
  if (traps != nullptr && std::strcmp(traps, "") != 0 && std::strcmp(traps, "0") != 0) {
#if defined(__GLIBC__) && (defined(__x86_64__) || defined(__aarch64__))
    if (feenableexcept(kTraps) == -1) {
      std::printf(
          "[fp-traps] SKIPPED: feenableexcept failed, this CPU or emulator cannot trap "
          "floating-point exceptions; no test is run with traps (exit code %d)\n",
          kSkipExitCode);
      return kSkipExitCode;
    }
    std::printf("[fp-traps] trapping FE_INVALID | FE_DIVBYZERO | FE_OVERFLOW\n");
    ::testing::UnitTest::GetInstance()->listeners().Append(new TrapToggle);
#else
    std::printf(
        "[fp-traps] SKIPPED: not supported on this platform; no test is run with traps "
        "(exit code %d)\n",
        kSkipExitCode);
    return kSkipExitCode;
#endif
  }
  return RUN_ALL_TESTS();
}
