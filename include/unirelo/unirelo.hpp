// unirelo/unirelo.hpp — umbrella header: every public unirelo header (Eqs. 1-15 of the paper).
// Includes CGAL through support.hpp/pipeline.hpp; include the individual headers to avoid that.
#pragma once

#include "unirelo/core.hpp"
#include "unirelo/state.hpp"

#include "unirelo/gates.hpp"
#include "unirelo/amp.hpp"
#include "unirelo/energy.hpp"
#include "unirelo/task.hpp"
#include "unirelo/terms.hpp"

#include "unirelo/support.hpp"
#include "unirelo/feasibility.hpp"
#include "unirelo/pipeline.hpp"

#include "unirelo/random.hpp"
#include "unirelo/sampler.hpp"
#include "unirelo/metrics.hpp"
