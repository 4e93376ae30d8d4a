// Translation unit B of the link test: the same headers again, double code. A non-inline function
// defined in a header makes the link fail with a duplicate symbol.
#include <unirelo/unirelo.hpp>

double tu_b_value() { return unirelo::gates(0.25)[0]; }
