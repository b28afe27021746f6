// Uses the installed package as a user would: constants, errors, a random stream.
#include <regolith/regolith.hpp>

#include <cstdio>

int main() {
  regolith::Rng rng(42, 0, 0);
  double sum = 0.0;
  for (int i = 0; i < 1000; ++i) sum += rng.uniform();
  const double mean = sum / 1000.0;
  std::printf("regolith %s: lunar escape speed %.2f m/s, mean of 1000 uniforms %.3f\n", regolith::version_string,
              regolith::lunar::escape_speed(), mean);
  try {
    regolith::require_positive("temperature", -1.0);
  } catch (const regolith::invalid_argument&) {
    return (mean > 0.45 && mean < 0.55) ? 0 : 1;
  }
  return 1;
}
