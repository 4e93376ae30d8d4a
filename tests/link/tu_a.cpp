// Translation unit A of the link test: includes every header and instantiates float code.
#include <unirelo/unirelo.hpp>

double tu_a_value() { return static_cast<double>(unirelo::gates(0.25f)[0]); }
