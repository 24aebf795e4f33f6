// Forbidden: a public header including a private one (it would not be installed).
#pragma once
#include "bad/detail/e.h"
