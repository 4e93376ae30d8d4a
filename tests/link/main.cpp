#include <cmath>
#include <cstdio>

double tu_a_value();
double tu_b_value();

int main() {
  const double a = tu_a_value(), b = tu_b_value();
  // g_frame(0.25) = 0.5625 / 1.375.
  const double expected = 0.5625 / 1.375;
  const bool ok = std::abs(a - expected) < 1e-6 && std::abs(b - expected) < 1e-12;
  std::printf("two-TU link: %.9f %.9f %s\n", a, b, ok ? "ok" : "WRONG");
  return ok ? 0 : 1;
}
