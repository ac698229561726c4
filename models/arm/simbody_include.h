// Simbody.h with its C++17 deprecation noise silenced (engine.md §2.5). Include only from
// models/arm/*.cc.
#pragma once

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
#include "Simbody.h"
#pragma GCC diagnostic pop
