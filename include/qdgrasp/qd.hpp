// qdgrasp/qd.hpp: umbrella header of the header-only Quality-Diversity core (qdgrasp::core).
#pragma once

#include "qdgrasp/qd/algorithms.hpp"
#include "qdgrasp/qd/archive.hpp"
#include "qdgrasp/qd/cma_es.hpp"
#include "qdgrasp/qd/cvt_cells.hpp"
#include "qdgrasp/qd/emitters.hpp"
#include "qdgrasp/qd/grid_cells.hpp"
#include "qdgrasp/qd/observers.hpp"
#include "qdgrasp/qd/replacement.hpp"
#include "qdgrasp/qd/rng.hpp"
#include "qdgrasp/qd/run.hpp"
#include "qdgrasp/qd/scheduler.hpp"
#include "qdgrasp/qd/selectors.hpp"
#include "qdgrasp/qd/stop.hpp"
#include "qdgrasp/qd/types.hpp"
#include "qdgrasp/qd/variation.hpp"
#include "qdgrasp/version.hpp"
