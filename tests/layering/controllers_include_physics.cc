// Must not compile: controllers see the plugin API only, never an engine module.
#include "engine/physics/bullet_plant.h"
