// Input checks name the parameter, its value and the valid range.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <regolith/core/errors.hpp>
#include <string>

namespace {
std::string message_of(auto&& f) {
  try {
    f();
  } catch (const regolith::invalid_argument& e) {
    return e.what();
  }
  return {};
}
}  // namespace

TEST_CASE("require_positive rejects zero, negative, NaN and infinity with a message naming the parameter") {
  CHECK(regolith::require_positive("temperature", 300.0) == 300.0);
  const auto msg = message_of([] { regolith::require_positive("temperature", -5.0); });
  CHECK(msg.find("temperature") != std::string::npos);
  CHECK(msg.find("-5") != std::string::npos);
  CHECK(msg.find("> 0") != std::string::npos);
  CHECK_THROWS_AS(regolith::require_positive("x", 0.0), regolith::invalid_argument);
  CHECK_THROWS_AS(regolith::require_positive("x", std::nan("")), regolith::invalid_argument);
  CHECK_THROWS_AS(regolith::require_positive("x", std::numeric_limits<double>::infinity()), regolith::invalid_argument);
}

TEST_CASE("range checks state the interval and its closure") {
  CHECK(regolith::require_in_range("porosity", 0.5, 0.0, 1.0) == 0.5);
  const auto closed = message_of([] { regolith::require_in_range("zenith", 2.0, 0.0, 1.5707963267948966); });
  CHECK(closed.find("zenith = 2") != std::string::npos);
  CHECK(closed.find("[0, 1.5707963267948966]") != std::string::npos);
  const auto half = message_of([] { regolith::require_in_half_open("porosity", 1.0, 0.0, 1.0); });
  CHECK(half.find("[0, 1)") != std::string::npos);
  CHECK_THROWS_AS(regolith::require_in_range("x", std::nan(""), 0.0, 1.0), regolith::invalid_argument);
  CHECK_THROWS_AS(regolith::require_non_negative("x", -1e-300), regolith::invalid_argument);
  CHECK(regolith::require_non_negative("x", 0.0) == 0.0);
  CHECK_THROWS_AS(regolith::require_greater("speed_ratio", 1.0, 1.0), regolith::invalid_argument);
}

TEST_CASE("numerical errors carry the step, the index and the value") {
  try {
    regolith::check_finite("grain velocity", std::nan(""), 42, 7);
    FAIL("no throw");
  } catch (const regolith::numerical_error& e) {
    const std::string msg = e.what();
    CHECK(msg.find("grain velocity") != std::string::npos);
    CHECK(msg.find("step 42") != std::string::npos);
    CHECK(msg.find("index 7") != std::string::npos);
    CHECK(msg.find("nan") != std::string::npos);
  }
  CHECK_NOTHROW(regolith::check_finite("x", 1.0, 0, 0));
}
