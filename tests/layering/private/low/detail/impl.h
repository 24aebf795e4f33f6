// low: a private header, for low alone.
#pragma once
#include "low/a.h"
