// SHA-256 moved to engine/core (the importers hash the files they read too).
#pragma once

#include "engine/core/sha256.h"
