// high: low's public header is allowed.
#pragma once
#include "low/a.h"
