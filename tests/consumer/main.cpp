// Downstream consumer: builds against unirelo as a user would and checks one known value.
#include <unirelo/unirelo.hpp>

#include <cmath>
#include <cstdio>

int main() {
  // Eq. (2) at α = 0.5: g = [0.25, 1, 0.25] / 1.5.
  const unirelo::Vec3<double> g = unirelo::gates(0.5);
  const bool ok = std::abs(g[1] - 1.0 / 1.5) < 1e-12 && std::abs(g.sum() - 1.0) < 1e-12;
  std::printf("consumer: g(0.5) = %.6f %.6f %.6f %s\n", g[0], g[1], g[2], ok ? "ok" : "WRONG");
  return ok ? 0 : 1;
}
