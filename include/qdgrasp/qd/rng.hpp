// qdgrasp/qd/rng.hpp: the QD core's random generator, qdgrasp::Rng (see common/rng.hpp).
#pragma once

#include "qdgrasp/common/rng.hpp"
